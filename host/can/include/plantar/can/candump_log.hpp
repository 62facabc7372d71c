// candump -l log files: "(seconds.microseconds) interface frame" per line, frame as can-utils'
// lib.c prints it: "123#11223344" classic (3 hex digits standard id, 8 extended/error), "123#R"
// remote (optionally "#R<dlc>"), "123##<flags><data>" CAN FD with the flags nibble
// (BRS 1, ESI 2, FDF 4). Logs written here replay with canplayer; real captures read back.
#pragma once

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <plantar/can/timed_frame.hpp>

namespace plantar::can {

struct LogRecord {
  TimedFrame frame;
  std::string interface_name;
};

// Formats one record as candump -l does (no newline).
std::string format_log_line(const LogRecord& record);

struct LogParseError {
  std::size_t line_number;  // 1-based
  std::string message;      // names the line and what is wrong with it
};

// Parses one log line; on failure returns nullopt and fills `error` (without a line number).
std::optional<LogRecord> parse_log_line(std::string_view line, std::string& error);

struct LogReadResult {
  std::vector<LogRecord> records;
  std::vector<LogParseError> errors;  // one per garbled line; the other lines are still read
};

LogReadResult read_log_text(std::string_view text);
// Reads a whole file; a file that cannot be opened is one error with line_number 0.
LogReadResult read_log_file(const std::string& path);

// Buffered writer (stdio); every write is a complete line.
class LogWriter {
 public:
  LogWriter() = default;
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  // append: after what the file holds (bytes_written() starts at its size).
  bool open(const std::string& path, bool append = false);
  bool write(const LogRecord& record);
  bool write(const TimedFrame& frame, std::string_view interface_name);
  // false when the buffered lines could not be written (a full disk): they are then lost.
  bool flush();
  void close();
  bool is_open() const noexcept { return file_ != nullptr; }
  std::uint64_t lines_written() const noexcept { return lines_; }
  std::uint64_t bytes_written() const noexcept { return bytes_; }  // into this file, buffered

 private:
  std::FILE* file_ = nullptr;
  std::uint64_t lines_ = 0;
  std::uint64_t bytes_ = 0;
};

}  // namespace plantar::can
