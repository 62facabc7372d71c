// A thin RAII layer over the Cyclone DDS C API for plantar's topics: a participant, typed
// writers and readers created with a named QoS profile (qos.hpp), and loans returned
// automatically. Errors throw DdsError with the DDS return code's text.
#pragma once

#include <dds/dds.h>

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

namespace plantar::dds {

class DdsError : public std::runtime_error {
 public:
  DdsError(const std::string& what, dds_return_t code);
};

// QoS per topic kind (documented in host/dds/README.md).
enum class QosProfile {
  kStream,   // sensor streams: best effort, keep last 1
  kCommand,  // commands: reliable, keep last 1, 50 ms deadline, automatic liveliness 1 s
  kState,    // node health: reliable, transient local, keep last 1 per key
  kEvents,   // rejections: reliable, keep last 32
};

dds_qos_t* make_qos(QosProfile profile);

class Participant {
 public:
  explicit Participant(dds_domainid_t domain = DDS_DOMAIN_DEFAULT);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  dds_entity_t id() const { return id_; }
  // Finds or creates the topic.
  dds_entity_t topic(const dds_topic_descriptor_t* type, const std::string& name,
                     QosProfile profile);

 private:
  dds_entity_t id_;
};

template <typename T>
class Writer {
 public:
  Writer(Participant& p, const dds_topic_descriptor_t* type, const std::string& name,
         QosProfile profile)
      : name_(name) {
    dds_qos_t* qos = make_qos(profile);
    id_ = dds_create_writer(p.id(), p.topic(type, name, profile), qos, nullptr);
    dds_delete_qos(qos);
    if (id_ < 0) throw DdsError("writer " + name, id_);
  }
  ~Writer() { dds_delete(id_); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  void write(const T& sample) {
    if (const dds_return_t rc = dds_write(id_, &sample); rc < 0) {
      throw DdsError("write " + name_, rc);
    }
  }
  // With the caller's source timestamp (realtime ns): Cyclone then reads no clock for it, which
  // in User-Mode Linux (no vDSO) is a system call per sample.
  void write(const T& sample, std::int64_t source_timestamp_ns) {
    if (const dds_return_t rc = dds_write_ts(id_, &sample, source_timestamp_ns); rc < 0) {
      throw DdsError("write " + name_, rc);
    }
  }
  dds_entity_t id() const { return id_; }
  // The readers matched now. A volatile sample written before a reader matched never reaches
  // it: discovery of a new participant takes from milliseconds to seconds.
  int matched_readers() const {
    dds_publication_matched_status_t status{};
    if (dds_get_publication_matched_status(id_, &status) != DDS_RETCODE_OK) return 0;
    return static_cast<int>(status.current_count);
  }
  // A reliable writer: true once every matched reader acknowledged all it was sent.
  bool wait_for_acks(double seconds) {
    return dds_wait_for_acks(id_, static_cast<dds_duration_t>(seconds * 1e9)) == DDS_RETCODE_OK;
  }

 private:
  std::string name_;
  dds_entity_t id_;
};

template <typename T>
class Reader {
 public:
  Reader(Participant& p, const dds_topic_descriptor_t* type, const std::string& name,
         QosProfile profile) {
    dds_qos_t* qos = make_qos(profile);
    id_ = dds_create_reader(p.id(), p.topic(type, name, profile), qos, nullptr);
    dds_delete_qos(qos);
    if (id_ < 0) throw DdsError("reader " + name, id_);
  }
  ~Reader() { dds_delete(id_); }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // Takes every valid sample waiting (loaned: only valid inside the callback); returns how many.
  int take(const std::function<void(const T&, const dds_sample_info_t&)>& on_sample) {
    constexpr int kBatch = 64;
    int total = 0;
    for (;;) {
      void* samples[kBatch] = {nullptr};
      dds_sample_info_t infos[kBatch];
      const dds_return_t n = dds_take(id_, samples, infos, kBatch, kBatch);
      if (n < 0) throw DdsError("take", n);
      for (int i = 0; i < n; ++i) {
        if (infos[i].valid_data) {
          on_sample(*static_cast<const T*>(samples[i]), infos[i]);
          ++total;
        }
      }
      if (n > 0) dds_return_loan(id_, samples, n);
      if (n < kBatch) return total;
    }
  }
  dds_entity_t id() const { return id_; }

 private:
  dds_entity_t id_;
};

// Header helpers (ROS 2 builtin_interfaces/Time from a nanosecond count).
struct Stamp {
  std::int32_t sec;
  std::uint32_t nanosec;
};
Stamp stamp_from_ns(std::int64_t ns);
std::int64_t monotonic_ns();

// Points CYCLONEDDS_URI at `config_path` unless it is already set (tests and the demo pass the
// loopback config; DESIGN.md §4). Returns the value in effect.
std::string use_config_unless_set(const std::string& config_path);

}  // namespace plantar::dds
