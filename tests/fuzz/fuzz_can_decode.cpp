// libFuzzer: arbitrary bytes as a frame (id, length, FD flag, payload) through decode_any and,
// on success, re-encode: a decoded message must encode again and decode to the same frame.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include <plantar/can/messages.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plantar::can;
  if (size < 3) return 0;
  Frame frame;
  frame.id = static_cast<std::uint32_t>(data[0] | (data[1] << 8)) & 0xFFFU;  // includes ids > 0x7FF
  frame.fd = (data[2] & 0x80U) != 0;
  frame.length = static_cast<std::uint8_t>(data[2] & 0x7FU);
  if (frame.length > kFdMaxLength) frame.length = kFdMaxLength;
  const std::size_t n = std::min<std::size_t>(size - 3, kFdMaxLength);
  std::memcpy(frame.data.data(), data + 3, n);
  DecodeCounters counters;
  const Status status = decode_any(frame, [&](const auto& message, std::uint8_t node_id) {
    Frame again;
    if (!encode(message, again, node_id).ok()) std::abort();  // decoded values are in range
    std::remove_cvref_t<decltype(message)> back{};
    if (!decode(again, back).ok()) std::abort();
    if (again.id != frame.id || again.length != frame.length) std::abort();
  });
  counters.count(status);
  return 0;
}
