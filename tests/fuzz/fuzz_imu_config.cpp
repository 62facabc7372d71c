// libFuzzer: the IMU board's configuration over CAN (firmware/imu_board ImuBoardNode): ImuConfig
// (the whole acquisition set at once), ParamRequest reads, writes and the store command, and
// NodeControl, as well-formed messages with arbitrary values and as raw frames with any bytes,
// between acquisition cycles. The IMUs do not answer (SPI transfers fail): configuration must
// work regardless. After every cycle the node's configuration passes valid(); every ImuConfig
// for this node counts as accepted or rejected exactly once; every ParamRequest gets exactly one
// ParamResponse, and an accepted write reads back as written.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <deque>

#include "plantar/hw/sim/sim_flash.hpp"
#include "plantar/imu_board/config_defaults.hpp"
#include "plantar/imu_board/imu_board_node.hpp"
#include "plantar/node/can_port.hpp"

namespace {

namespace can = plantar::can;
namespace hw = plantar::hw;
namespace ib = plantar::imu_board;

class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool empty() const { return at_ >= size_; }
  std::uint8_t byte() { return at_ < size_ ? data_[at_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(byte() | (byte() << 8)); }
  std::uint32_t u32() { return u16() | (static_cast<std::uint32_t>(u16()) << 16); }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

// The board's controller: frames queued by the harness in, responses counted out.
class Controller : public hw::CanController {
 public:
  bool send(const hw::CanFrame& frame) override {
    const can::Frame f = plantar::node::to_protocol(frame);
    can::ParamResponse r{};
    if ((f.id & ~can::kNodeIdMask) == can::ParamResponse::kInfo.base_id) {
      if (!can::decode(f, r).ok()) std::abort();  // the node sent a response it cannot encode
      ++param_responses;
      last_response = r;
    }
    return true;
  }
  bool receive(hw::CanFrame& frame) override {
    if (rx.empty()) return false;
    frame = rx.front();
    rx.pop_front();
    return true;
  }
  hw::CanErrorState error_state() const override { return {}; }
  bool supports_fd() const override { return true; }
  void push(const can::Frame& f) { rx.push_back(plantar::node::to_link(f)); }

  std::deque<hw::CanFrame> rx;
  std::uint32_t param_responses = 0;
  can::ParamResponse last_response{};
};

class SilentSpi : public hw::SpiMaster {
 public:
  bool transfer(std::uint8_t, const std::uint8_t*, std::uint8_t*, std::size_t) override {
    return false;
  }
  std::uint8_t slot_count() const override { return ib::kImuCount; }
};

template <typename Message>
bool queue(Controller& c, const Message& m, std::uint8_t node) {
  can::Frame f{};
  if (!can::encode(m, f, node).ok()) return false;
  c.push(f);
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Controller controller;
  SilentSpi spi;
  hw::sim::SimFlashStorage storage(4096);
  ib::ImuBoardNode node(controller, spi, &storage, ib::kDefaultConfig);
  const auto me = static_cast<std::uint8_t>(ib::kDefaultConfig.node_id);
  std::uint64_t now_us = 0;
  (void)node.start(now_us);
  Input in(data, size);
  while (!in.empty()) {
    const std::uint8_t op = in.byte();
    const std::uint32_t configs_before =
        node.counters().config_accepted + node.counters().config_rejected;
    const std::uint32_t responses_before = controller.param_responses;
    bool config_sent = false;
    bool request_sent = false;
    can::ParamRequest request{};
    switch (op % 4) {
      case 0: {  // ImuConfig with every field inside the DBC's ranges
        can::ImuConfig m{};
        m.sample_rate_Hz = static_cast<std::uint16_t>(50 + in.u16() % 951);
        m.madgwick_beta = static_cast<float>(in.u16() % 10001) * 1e-4f;
        m.raw_rate_Hz = static_cast<std::uint8_t>(in.byte() % 101);
        m.gyro_range = static_cast<can::GyroRange>(in.byte() % 4);
        m.accel_range = static_cast<can::AccelRange>(in.byte() % 4);
        m.filter_mode = static_cast<can::FilterMode>(in.byte() % 3);
        m.enabled_mask = static_cast<std::uint16_t>(in.u16() % 8192);
        config_sent = queue(controller, m, me);
        break;
      }
      case 1: {  // ParamRequest: any operation, type, index, value
        request.operation = static_cast<can::Operation>(in.byte() % 2);
        request.value_type = static_cast<can::ValueType>(in.byte() % 4);
        request.sequence = static_cast<std::uint8_t>(in.byte() % 8);
        const std::uint8_t pick = in.byte();
        if (pick < 200) {  // mostly a real entry
          const auto& e = ib::kParamTable.entries()[pick % ib::kParamTable.entries().size()];
          request.index = e.index;
          request.subindex = e.subindex;
        } else if (pick < 220) {
          request.index = ib::kStoreIndex;
          request.subindex = ib::kStoreSubindex;
        } else {
          request.index = in.u16();
          request.subindex = in.byte();
        }
        request.value_raw = (in.byte() & 1) != 0 ? ib::kStoreSignature : in.u32();
        request_sent = queue(controller, request, me);
        break;
      }
      case 2: {  // a raw frame: an ImuConfig / ParamRequest / NodeControl id or any id
        can::Frame f{};
        const std::uint32_t bases[3] = {can::ImuConfig::kInfo.base_id,
                                        can::ParamRequest::kInfo.base_id,
                                        can::NodeControl::kInfo.base_id};
        const std::uint8_t pick = in.byte();
        f.id = pick < 192 ? bases[pick % 3] | (pick & 0x40 ? me : in.byte() & can::kNodeIdMask)
                          : in.u16() & 0x7FFu;
        f.length = static_cast<std::uint8_t>(in.byte() % 9);
        for (std::size_t i = 0; i < f.length; ++i) f.data[i] = in.byte();
        controller.push(f);
        break;
      }
      default:
        now_us += 100u * in.byte();  // time passes
        break;
    }
    node.on_cycle(now_us);
    now_us += node.cycle_period_us();
    if (!ib::valid(node.config())) std::abort();
    const std::uint32_t configs = node.counters().config_accepted + node.counters().config_rejected;
    if (config_sent && configs != configs_before + 1) std::abort();
    if (request_sent) {
      if (controller.param_responses != responses_before + 1) std::abort();
      const can::ParamResponse& r = controller.last_response;
      const bool store = request.index == ib::kStoreIndex && request.subindex == ib::kStoreSubindex;
      if (request.operation == can::Operation::kWrite && !store && r.result == can::Result::kOk &&
          ib::kParamTable.read(node.config(), request.index, request.subindex).value_raw !=
              request.value_raw) {
        std::abort();
      }
    }
  }
  return 0;
}
