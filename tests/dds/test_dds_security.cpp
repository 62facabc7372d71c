// DDS-Security (host/dds/SECURITY.md): with config/cyclonedds-secure-loopback.xml and a PKI
// made at test time (tests/dds/gen_test_pki.sh), this process plays plantard (identity
// "plantard": publishes rt/plantar/joint_states, subscribes rt/plantar/joint_command) and a
// second process (dds_security_peer) tries to read the states and write commands for the same
// time window each run:
//   operator  (same PKI, grant to publish and subscribe):   reads and writes;
//   observer  (same PKI, grant to subscribe only):           reads; its writer is refused;
//   impostor  (an unrelated PKI's "operator", same subject): neither;
//   no security (the plain loopback configuration):          neither.
// The authenticated runs show the window is long enough for discovery and the handshake, so
// zero in the others means refused, not slow.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "plantar/dds/dds.hpp"
#include "plantar_types.h"
#include "ros2_types.h"

extern char** environ;

namespace {

namespace dds = plantar::dds;
namespace fs = std::filesystem;

constexpr double kWindowS = 4.0;

struct PeerResult {
  bool participant = false;
  bool writer = false;
  long received = 0;
  long written = 0;
  long commands_seen_here = 0;
  std::string text;
};

class DdsSecurity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    domain_ = static_cast<dds_domainid_t>(100 + ::getpid() % 100);
    pki_ = fs::path(PLANTAR_DDS_TEST_DIR) / ("pki_" + std::to_string(::getpid()));
    fs::remove_all(pki_);
    for (const fs::path& dir : {pki_, pki_ / "impostor"}) {
      const std::string make =
          std::string(PLANTAR_GEN_TEST_PKI) + " " + dir.string() + " >/dev/null";
      ASSERT_EQ(std::system(make.c_str()), 0) << make;
    }
    setenv("PLANTAR_DDS_SECURITY_DIR", pki_.c_str(), 1);
    setenv("PLANTAR_DDS_IDENTITY", "plantard", 1);
    setenv("CYCLONEDDS_URI", ("file://" + std::string(PLANTAR_DDS_SECURE_CONFIG)).c_str(), 1);
    participant_ = new dds::Participant(domain_);
    states_ = new dds::Writer<sensor_msgs_msg_dds__JointState_>(
        *participant_, &sensor_msgs_msg_dds__JointState__desc, "rt/plantar/joint_states",
        dds::QosProfile::kStream);
    commands_ = new dds::Reader<plantar_msg_JointCommand>(
        *participant_, &plantar_msg_JointCommand_desc, "rt/plantar/joint_command",
        dds::QosProfile::kCommand);
  }
  static void TearDownTestSuite() {
    delete commands_;
    delete states_;
    delete participant_;
    std::error_code ignored;
    fs::remove_all(pki_, ignored);  // the private keys do not outlive the test
  }

  // Runs the peer with these environment overrides while this process publishes and reads.
  static PeerResult run_peer(const std::map<std::string, std::string>& env) {
    std::vector<std::string> entries;
    for (char** e = environ; *e != nullptr; ++e) {
      const std::string entry(*e);
      if (env.count(entry.substr(0, entry.find('='))) == 0) entries.push_back(entry);
    }
    for (const auto& [key, value] : env) entries.push_back(key + "=" + value);
    std::vector<char*> envp;
    for (std::string& e : entries) envp.push_back(e.data());
    envp.push_back(nullptr);
    const std::string out = (pki_ / "peer.out").string();
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    std::string domain = std::to_string(domain_);
    std::string seconds = std::to_string(kWindowS);
    std::string program = PLANTAR_DDS_SECURITY_PEER;
    char* argv[] = {program.data(), domain.data(), seconds.data(), nullptr};
    pid_t pid = 0;
    PeerResult r;
    if (posix_spawn(&pid, program.c_str(), &actions, nullptr, argv, envp.data()) != 0) {
      ADD_FAILURE() << "cannot start " << program;
      return r;
    }
    posix_spawn_file_actions_destroy(&actions);
    r.commands_seen_here = publish_until_exit(pid);
    std::ifstream in(out);
    std::getline(in, r.text);
    std::istringstream words(r.text);
    std::string w, participant, writer;
    words >> w >> participant >> w >> writer >> w >> r.received >> w >> r.written;
    r.participant = participant == "ok";
    r.writer = writer == "ok";
    std::cout << "[ peer     ] " << r.text << "  (commands seen here " << r.commands_seen_here
              << ")\n";
    return r;
  }

  // Publishes joint states every 10 ms and counts the commands that arrive until `pid` exits.
  static long publish_until_exit(pid_t pid) {
    char joint[] = "left_knee";
    char* names[] = {joint};
    double position[] = {0.5};
    sensor_msgs_msg_dds__JointState_ s{};
    s.name._buffer = names;
    s.name._length = s.name._maximum = 1;
    s.position._buffer = position;
    s.position._length = s.position._maximum = 1;
    long seen = 0;
    for (;;) {
      states_->write(s);
      seen += commands_->take([](const plantar_msg_JointCommand&, const dds_sample_info_t&) {});
      int status = 0;
      if (waitpid(pid, &status, WNOHANG) == pid) {
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
        return seen;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  static std::map<std::string, std::string> secure(const fs::path& pki, const std::string& who) {
    return {{"CYCLONEDDS_URI", "file://" + std::string(PLANTAR_DDS_SECURE_CONFIG)},
            {"PLANTAR_DDS_SECURITY_DIR", pki.string()},
            {"PLANTAR_DDS_IDENTITY", who}};
  }

  static inline dds_domainid_t domain_ = 0;
  static inline fs::path pki_;
  static inline dds::Participant* participant_ = nullptr;
  static inline dds::Writer<sensor_msgs_msg_dds__JointState_>* states_ = nullptr;
  static inline dds::Reader<plantar_msg_JointCommand>* commands_ = nullptr;
};

TEST_F(DdsSecurity, AnAuthenticatedPermittedPeerReadsAndWrites) {
  const PeerResult r = run_peer(secure(pki_, "operator"));
  EXPECT_TRUE(r.participant && r.writer) << r.text;
  EXPECT_GT(r.received, 0) << r.text;
  EXPECT_GT(r.commands_seen_here, 0) << r.text;
}

TEST_F(DdsSecurity, ASubscribeOnlyPeerReadsButCannotWrite) {
  const PeerResult r = run_peer(secure(pki_, "observer"));
  EXPECT_TRUE(r.participant) << r.text;
  EXPECT_FALSE(r.writer) << r.text;
  EXPECT_GT(r.received, 0) << r.text;
  EXPECT_EQ(r.commands_seen_here, 0);
}

TEST_F(DdsSecurity, AnImpostorFromAnotherCaCanNeitherReadNorWrite) {
  const PeerResult r = run_peer(secure(pki_ / "impostor", "operator"));
  EXPECT_TRUE(r.participant && r.writer) << r.text;  // valid in its own PKI
  EXPECT_GT(r.written, 0) << r.text;
  EXPECT_EQ(r.received, 0) << r.text;
  EXPECT_EQ(r.commands_seen_here, 0);
}

TEST_F(DdsSecurity, AnUnsecuredPeerCanNeitherReadNorWrite) {
  const PeerResult r =
      run_peer({{"CYCLONEDDS_URI", "file://" + std::string(PLANTAR_DDS_LOOPBACK)}});
  EXPECT_TRUE(r.participant && r.writer) << r.text;
  EXPECT_GT(r.written, 0) << r.text;
  EXPECT_EQ(r.received, 0) << r.text;
  EXPECT_EQ(r.commands_seen_here, 0);
}

}  // namespace
