// libFuzzer: a stream of frames (from the input bytes) through the E2E receiver; its counters
// must account for every frame exactly once.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include <plantar/can/e2e.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plantar::can;
  E2eReceiver receiver(E2eConfig{static_cast<std::uint8_t>(size > 0 ? data[0] % 8 : 1), 3000});
  std::uint64_t now_us = 0;
  std::uint32_t frames = 0;
  for (std::size_t i = 1; i + 9 <= size; i += 9) {
    Frame frame;
    frame.id = 0x105;
    frame.length = 8;
    std::memcpy(frame.data.data(), data + i + 1, 8);
    now_us += data[i] * 100U;  // time step from the input: exercises timeouts
    if ((data[i] & 1U) != 0) frame.data[0] = e2e_crc(0x105, frame.data.data(), 8);  // half valid
    (void)receiver.on_frame(frame, now_us);
    (void)receiver.poll(now_us);
    ++frames;
  }
  const E2eCounters& c = receiver.counters();
  if (c.ok + c.ok_some_lost + c.repeated + c.wrong_sequence + c.crc_error != frames) std::abort();
  return 0;
}
