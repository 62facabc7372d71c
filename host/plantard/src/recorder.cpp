#include "plantar/plantard/recorder.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace plantar::plantard {

namespace {

std::string time_stem() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  return std::string("plantard-") + stamp;
}

}  // namespace

Recorder::Recorder(std::filesystem::path dir, std::uint64_t rotate_bytes, std::string stem)
    : dir_(std::move(dir)),
      rotate_bytes_(rotate_bytes),
      stem_(stem.empty() ? time_stem() : std::move(stem)) {
  std::filesystem::create_directories(dir_);
  if (!open_next()) throw std::runtime_error("cannot write the CAN log: " + error_);
}

bool Recorder::open_next() {
  const auto path = dir_ / (stem_ + "-" + std::to_string(files_.size()) + ".log");
  if (!writer_.open(path.string())) {
    const int error = errno;
    fail(error, "open " + path.string());
    return false;
  }
  files_.push_back(path);
  return true;
}

// After a failure the same file again, appended to: what it holds stays, and a disk that stays
// full does not leave a new empty file at every retry.
bool Recorder::reopen() {
  if (!writer_.open(files_.back().string(), true)) {
    const int error = errno;
    fail(error, "open " + files_.back().string());
    return false;
  }
  return true;
}

// `error`: the errno of the failed call, taken before the message is built.
void Recorder::fail(int error, const std::string& what) {
  error_ = what + ": " + std::strerror(error);
}

// The buffered frames did not all reach the file: count them, close it (the next flush reopens).
void Recorder::lose_pending(int error, const std::string& what) {
  fail(error, what + " " + files_.back().string());
  unrecorded_ += pending_;
  pending_ = 0;
  writer_.close();
}

void Recorder::record(const can::TimedFrame& frame, const std::string& interface_name) {
  if (!writer_.is_open()) {
    ++unrecorded_;
    return;
  }
  ++pending_;
  if (!writer_.write(frame, interface_name)) {
    const int error = errno;
    lose_pending(error, "write");
    return;
  }
  if (writer_.bytes_written() >= rotate_bytes_ && flush()) {
    writer_.close();
    open_next();
  }
}

bool Recorder::flush() {
  if (!writer_.is_open() && !reopen()) return false;
  if (!writer_.flush()) {
    const int error = errno;
    lose_pending(error, "flush");
    return false;
  }
  if (pending_ > 0) error_.clear();  // frames reached the file again
  frames_ += pending_;
  pending_ = 0;
  return !failing();
}

}  // namespace plantar::plantard
