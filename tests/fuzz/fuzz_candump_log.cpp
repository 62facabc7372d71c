// libFuzzer: arbitrary text as a candump log. Every line is a record or a named error; a
// record's formatted line must parse back to the same frame.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include <plantar/can/candump_log.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plantar::can;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const LogReadResult result = read_log_text(text);
  for (const LogRecord& record : result.records) {
    std::string error;
    const auto again = parse_log_line(format_log_line(record), error);
    if (!again) std::abort();
    if (again->frame.frame.id != record.frame.frame.id ||
        again->frame.frame.length != record.frame.frame.length ||
        again->frame.frame.data != record.frame.frame.data) {
      std::abort();
    }
  }
  for (const LogParseError& e : result.errors) {
    if (e.line_number == 0 || e.message.empty()) std::abort();
  }
  return 0;
}
