#include <plantar/can/candump_log.hpp>

#include <array>
#include <cerrno>
#include <charconv>
#include <cstring>

namespace plantar::can {

namespace {

constexpr char kHexDigits[] = "0123456789ABCDEF";
constexpr std::uint32_t kSffMask = 0x7FFU;
constexpr std::uint32_t kErrMask = 0x1FFFFFFFU;

void append_hex(std::string& out, std::uint32_t value, int digits) {
  for (int shift = (digits - 1) * 4; shift >= 0; shift -= 4) {
    out.push_back(kHexDigits[(value >> static_cast<unsigned>(shift)) & 0xFU]);
  }
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// "11223344" or "11.22.33.44" (lib.c accepts '.' between bytes).
bool parse_data(std::string_view text, std::size_t max_bytes, Frame& frame, std::string& error) {
  std::size_t count = 0;
  std::size_t i = 0;
  while (i < text.size()) {
    if (text[i] == '.') {
      ++i;
      continue;
    }
    if (i + 1 >= text.size() || hex_value(text[i]) < 0 || hex_value(text[i + 1]) < 0) {
      error = "bad data byte at '" + std::string(text.substr(i)) + "'";
      return false;
    }
    if (count == max_bytes) {
      error = "more than " + std::to_string(max_bytes) + " data bytes";
      return false;
    }
    frame.data[count++] =
        static_cast<std::uint8_t>(hex_value(text[i]) * 16 + hex_value(text[i + 1]));
    i += 2;
  }
  frame.length = static_cast<std::uint8_t>(count);
  return true;
}

bool parse_id(std::string_view text, std::uint32_t& id, std::string& error) {
  if (text.size() != 3 && text.size() != 8) {
    error = "CAN id must have 3 (standard) or 8 (extended/error) hex digits, got '" +
            std::string(text) + "'";
    return false;
  }
  std::uint32_t value = 0;
  for (char c : text) {
    if (hex_value(c) < 0) {
      error = "bad hex digit in CAN id '" + std::string(text) + "'";
      return false;
    }
    value = value * 16U + static_cast<std::uint32_t>(hex_value(c));
  }
  if (text.size() == 3) {
    if (value > kSffMask) {
      error = "standard id above 0x7FF";
      return false;
    }
    id = value;
  } else if ((value & kErrFlag) != 0) {
    id = value & (kErrFlag | kErrMask);  // error frame: class bits stay in the id
  } else {
    if (value > kEffMask) {
      error = "extended id above 0x1FFFFFFF";
      return false;
    }
    id = value | kEffFlag;
  }
  return true;
}

bool parse_frame(std::string_view text, TimedFrame& timed, std::string& error) {
  const std::size_t hash = text.find('#');
  if (hash == std::string_view::npos) {
    error = "no '#' in frame '" + std::string(text) + "'";
    return false;
  }
  Frame& frame = timed.frame;
  if (!parse_id(text.substr(0, hash), frame.id, error)) return false;
  std::string_view rest = text.substr(hash + 1);
  if (!rest.empty() && rest[0] == '#') {  // CAN FD: flags nibble, then up to 64 bytes
    if ((frame.id & kErrFlag) != 0) {
      error = "error frames cannot be CAN FD";
      return false;
    }
    if (rest.size() < 2 || hex_value(rest[1]) < 0) {
      error = "CAN FD frame without its flags digit after '##'";
      return false;
    }
    timed.fd_flags = static_cast<std::uint8_t>(hex_value(rest[1]));
    frame.fd = true;
    frame.bit_rate_switch = (timed.fd_flags & kFdFlagBrs) != 0;
    if (!parse_data(rest.substr(2), kFdMaxLength, frame, error)) return false;
    if (!is_valid_fd_length(frame.length)) {
      error = "CAN FD length " + std::to_string(frame.length) + " is not a valid FD length";
      return false;
    }
    return true;
  }
  if (!rest.empty() && (rest[0] == 'R' || rest[0] == 'r')) {  // remote request, optional DLC
    frame.id |= kRtrFlag;
    if (rest.size() == 2 && rest[1] >= '0' && rest[1] <= '8') {
      frame.length = static_cast<std::uint8_t>(rest[1] - '0');
    } else if (rest.size() != 1) {
      error = "bad remote frame '" + std::string(rest) + "'";
      return false;
    }
    return true;
  }
  return parse_data(rest, kClassicMaxLength, frame, error);
}

bool parse_timestamp(std::string_view text, std::int64_t& ns, std::string& error) {
  const std::size_t dot = text.find('.');
  if (dot == std::string_view::npos || dot == 0 || dot + 1 >= text.size() ||
      text.size() - dot - 1 > 9) {
    error = "bad timestamp '(" + std::string(text) + ")'";
    return false;
  }
  std::int64_t seconds = 0;
  std::int64_t fraction = 0;
  const auto [p1, e1] = std::from_chars(text.data(), text.data() + dot, seconds);
  const auto [p2, e2] = std::from_chars(text.data() + dot + 1, text.data() + text.size(), fraction);
  if (e1 != std::errc{} || e2 != std::errc{} || p1 != text.data() + dot ||
      p2 != text.data() + text.size() || seconds < 0 || seconds > 9'000'000'000) {
    error = "bad timestamp '(" + std::string(text) + ")'";
    return false;
  }
  for (std::size_t digits = text.size() - dot - 1; digits < 9; ++digits) fraction *= 10;
  ns = seconds * 1'000'000'000 + fraction;
  return true;
}

}  // namespace

std::string format_log_line(const LogRecord& record) {
  const TimedFrame& timed = record.frame;
  const Frame& frame = timed.frame;
  std::array<char, 32> stamp{};
  const std::int64_t us = timed.timestamp_ns / 1000;
  std::snprintf(stamp.data(), stamp.size(), "(%010lld.%06lld) ",
                static_cast<long long>(us / 1'000'000), static_cast<long long>(us % 1'000'000));
  std::string line(stamp.data());
  line += record.interface_name;
  line += ' ';
  if ((frame.id & kErrFlag) != 0) {
    append_hex(line, frame.id & (kErrFlag | kErrMask), 8);
  } else if ((frame.id & kEffFlag) != 0) {
    append_hex(line, frame.id & kEffMask, 8);
  } else {
    append_hex(line, frame.id & kSffMask, 3);
  }
  line += '#';
  const std::uint8_t length = std::min(frame.length, frame.fd ? kFdMaxLength : kClassicMaxLength);
  if (frame.fd) {
    line += '#';
    line += kHexDigits[timed.fd_flags & 0xFU];
  } else if ((frame.id & kRtrFlag) != 0) {
    line += 'R';
    if (length > 0) line += kHexDigits[length];
    return line;
  }
  for (std::uint8_t i = 0; i < length; ++i) append_hex(line, frame.data[i], 2);
  return line;
}

std::optional<LogRecord> parse_log_line(std::string_view line, std::string& error) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r' || line.back() == ' ')) {
    line.remove_suffix(1);
  }
  if (line.size() < 4 || line[0] != '(') {
    error = "does not start with '(timestamp)'";
    return std::nullopt;
  }
  const std::size_t close = line.find(')');
  if (close == std::string_view::npos || close + 1 >= line.size() || line[close + 1] != ' ') {
    error = "no ') ' after the timestamp";
    return std::nullopt;
  }
  LogRecord record;
  if (!parse_timestamp(line.substr(1, close - 1), record.frame.timestamp_ns, error))
    return std::nullopt;
  const std::string_view rest = line.substr(close + 2);
  const std::size_t space = rest.find(' ');
  if (space == 0 || space == std::string_view::npos) {
    error = "expected '<interface> <frame>' after the timestamp";
    return std::nullopt;
  }
  record.interface_name = std::string(rest.substr(0, space));
  const std::string_view frame_text = rest.substr(space + 1);
  if (frame_text.find(' ') != std::string_view::npos) {
    error = "trailing text after the frame";
    return std::nullopt;
  }
  if (!parse_frame(frame_text, record.frame, error)) return std::nullopt;
  return record;
}

LogReadResult read_log_text(std::string_view text) {
  LogReadResult result;
  std::size_t line_number = 0;
  while (!text.empty()) {
    const std::size_t end = text.find('\n');
    const std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view{} : text.substr(end + 1);
    ++line_number;
    if (line.empty() || line == "\r") continue;
    std::string error;
    if (auto record = parse_log_line(line, error)) {
      result.records.push_back(std::move(*record));
    } else {
      result.errors.push_back({line_number, "line " + std::to_string(line_number) + ": " + error +
                                                ": '" + std::string(line.substr(0, 120)) + "'"});
    }
  }
  return result;
}

LogReadResult read_log_file(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    LogReadResult result;
    result.errors.push_back({0, "cannot open " + path + ": " + std::strerror(errno)});
    return result;
  }
  std::string text;
  std::array<char, 65536> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), file)) > 0) text.append(buffer.data(), n);
  std::fclose(file);
  return read_log_text(text);
}

LogWriter::~LogWriter() {
  close();
}

bool LogWriter::open(const std::string& path, bool append) {
  close();
  bytes_ = 0;
  file_ = std::fopen(path.c_str(), append ? "a" : "w");
  if (file_ != nullptr) {
    // 256 KiB: at 10 000 frames/s (~40 bytes each) a flush every 100 ms never fills it.
    std::setvbuf(file_, nullptr, _IOFBF, 256 * 1024);
    if (append && std::fseek(file_, 0, SEEK_END) == 0) {
      const long size = std::ftell(file_);
      bytes_ = size > 0 ? static_cast<std::uint64_t>(size) : 0;
    }
  }
  return file_ != nullptr;
}

bool LogWriter::write(const LogRecord& record) {
  if (file_ == nullptr) return false;
  const std::string line = format_log_line(record);
  const bool ok = std::fwrite(line.data(), 1, line.size(), file_) == line.size() &&
                  std::fputc('\n', file_) != EOF;
  if (ok) {
    ++lines_;
    bytes_ += line.size() + 1;
  }
  return ok;
}

bool LogWriter::write(const TimedFrame& frame, std::string_view interface_name) {
  return write(LogRecord{frame, std::string(interface_name)});
}

bool LogWriter::flush() {
  return file_ != nullptr && std::fflush(file_) == 0;
}

void LogWriter::close() {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
}

}  // namespace plantar::can
