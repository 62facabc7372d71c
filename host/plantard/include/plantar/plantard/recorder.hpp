// Every CAN frame the daemon receives or sends, in candump -l format, into
// <log_dir>/plantard-<start time>-<n>.log, a new file when one reaches log_rotate_bytes. The
// daemon flushes it every 100 ms and on exit, so a crash loses at most 100 ms of frames.
//
// A frame that does not reach a file (the disk full, the directory gone) is counted, never
// hidden: frames() counts only frames whose file write and flush succeeded, frames_unrecorded()
// the others. Recording never stops the daemon after start-up: a failed file is closed and
// reopened (appended to) at each flush until frames reach it again.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "plantar/can/candump_log.hpp"

namespace plantar::plantard {

class Recorder {
 public:
  // Throws std::runtime_error if the first file cannot be opened: a daemon that cannot record
  // must not start. `stem` empty: "plantard-<UTC start time>".
  Recorder(std::filesystem::path dir, std::uint64_t rotate_bytes, std::string stem = {});
  void record(const can::TimedFrame& frame, const std::string& interface_name);
  // Writes out what is buffered; false if that failed (those frames are unrecorded), no file
  // could be opened, or the last failure is not over (no frame has reached a file since).
  // Reopens a failed file first.
  bool flush();
  std::uint64_t frames() const { return frames_; }
  std::uint64_t frames_unrecorded() const { return unrecorded_; }
  bool failing() const { return !error_.empty(); }
  const std::string& error() const { return error_; }  // the last failure, "" while recording
  const std::vector<std::filesystem::path>& files() const { return files_; }

 private:
  bool open_next();
  bool reopen();
  void fail(int error, const std::string& what);
  void lose_pending(int error, const std::string& what);

  std::filesystem::path dir_;
  std::uint64_t rotate_bytes_;
  std::string stem_;
  can::LogWriter writer_;
  std::uint64_t frames_ = 0;      // in a file, flushed
  std::uint64_t pending_ = 0;     // written to the current file's buffer since the last flush
  std::uint64_t unrecorded_ = 0;  // lost to a failed write, flush or open
  std::string error_;
  std::vector<std::filesystem::path> files_;
};

}  // namespace plantar::plantard
