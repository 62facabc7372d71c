#include "plantar/simnode/robot_harness.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <map>
#include <stdexcept>

namespace plantar::simnode {

pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    // A clean signal mask: the parent's threads (DDS) may block signals the child relies on
    // (plantar-sim-motor's SIGUSR1/SIGUSR2 fault triggers), and exec keeps the mask.
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    if (!log.empty()) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
      if (fd >= 0) {
        dup2(fd, 1);
        dup2(fd, 2);
      }
    }
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    std::perror(argv[0]);
    _exit(127);
  }
  return pid;
}

std::string keep_nodes_per_bus(const std::string& config_text, int per_bus) {
  if (per_bus <= 0) return config_text;
  const std::string marker = "[[node]]";
  std::size_t at = config_text.find(marker);
  std::string out = config_text.substr(0, at);
  std::map<std::string, int> kept;
  while (at != std::string::npos) {
    const std::size_t next = config_text.find(marker, at + marker.size());
    const std::string table =
        config_text.substr(at, next == std::string::npos ? std::string::npos : next - at);
    const std::size_t key = table.find("bus = \"");
    if (key == std::string::npos)
      throw std::runtime_error("a [[node]] table without bus = \"...\"");
    const std::size_t begin = key + 7;
    const std::string bus = table.substr(begin, table.find('"', begin) - begin);
    if (kept[bus]++ < per_bus) out += table;
    at = next;
  }
  return out;
}

std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("configuration has no '" + from + "'");
  text.replace(at, from.size(), to);
  return text;
}

std::string config_for_run(const std::string& config_text, const std::filesystem::path& source,
                           const std::filesystem::path& log_dir, int per_bus) {
  const std::filesystem::path config_dir = source / "config";
  std::string cfg =
      replace_once(config_text, "dds_config = \"cyclonedds-loopback.xml\"",
                   "dds_config = \"" + (config_dir / "cyclonedds-loopback.xml").string() + "\"");
  cfg = replace_once(cfg, "model = \"softfoot.toml\"",
                     "model = \"" + (config_dir / "softfoot.toml").string() + "\"");
  cfg = replace_once(cfg, "config = \"sole.toml\"",
                     "config = \"" + (config_dir / "sole.toml").string() + "\"");
  cfg = replace_once(cfg, "gait = \"gait.toml\"",
                     "gait = \"" + (config_dir / "gait.toml").string() + "\"");
  cfg = replace_once(cfg, "log_dir = \"out/plantard\"", "log_dir = \"" + log_dir.string() + "\"");
  return keep_nodes_per_bus(cfg, per_bus);
}

void sleep_until_next(timespec& t, long step_ns) {
  t.tv_nsec += step_ns;
  while (t.tv_nsec >= 1000000000L) {
    t.tv_nsec -= 1000000000L;
    ++t.tv_sec;
  }
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr);
}

timespec start_simulated_clock(const char* program) {
  // The wall clock first: the origin announced is then never later than the monotonic one the
  // board paces itself by (the read between them can take 0.1 ms in User-Mode Linux), so no
  // board event shows on the bus earlier than its time after the announced origin.
  timespec t{}, wall{};
  clock_gettime(CLOCK_REALTIME, &wall);
  clock_gettime(CLOCK_MONOTONIC, &t);
  std::fprintf(stderr, "%s: %s%lld\n", program, kClockStartMarker,
               static_cast<long long>(wall.tv_sec) * 1000000000LL + wall.tv_nsec);
  return t;
}

}  // namespace plantar::simnode
