#include "plantar/simnode/motor_node_runtime.hpp"

#include "plantar/boot/board_layout.hpp"
#include "plantar/hw/sim/sim_motor_board.hpp"
#include "plantar/motor_driver/app.hpp"
#include "plantar/motor_driver/can_node.hpp"
#include "plantar/motor_driver/config_defaults.hpp"
#include "plantar/sim/pmsm_joint_params.hpp"

namespace plantar::simnode {

// The bootloader's microsecond clock: simulated time, advanced by step_1ms.
class MotorNodeRuntime::Clock final : public hw::Clock {
 public:
  std::uint64_t now_us() const override { return us; }
  std::uint64_t us = 0;
};

struct MotorNodeRuntime::Application {
  Application(hw::CanController& can, hw::sim::SimFlashStorage& params,
              const MotorNodeOptions& options, boot::Version version)
      : config(config_for(options)),
        board(sim::load_pmsm_joint_params(sim::default_joint_config_path()), {}, options.node_id,
              options.motor_encoder_offset_rad),
        app(config, {board, board, board.motor_encoder(), board.output_encoder()}),
        node(app.driver(), config, motor_driver::kDefaultConfig, can, params, board,
             {version.major, version.minor, version.patch}) {
    node.boot();
  }
  static motor_driver::MotorDriverConfig config_for(const MotorNodeOptions& options) {
    motor_driver::MotorDriverConfig c = motor_driver::kDefaultConfig;
    c.can_node_id = options.node_id;
    if (options.command_timeout_s > 0)
      c.command_timeout_s = static_cast<float>(options.command_timeout_s);
    return c;
  }
  motor_driver::MotorDriverConfig config;
  hw::sim::SimMotorBoard board;
  motor_driver::MotorDriverApp app;
  motor_driver::MotorDriverNode node;
};

MotorNodeRuntime::MotorNodeRuntime(hw::CanController& can, hw::sim::SimFlashStorage& slot,
                                   hw::sim::SimFlashStorage& params, MotorNodeOptions options)
    : can_(&can),
      slot_(&slot),
      params_(&params),
      options_(options),
      clock_(std::make_unique<Clock>()) {}

MotorNodeRuntime::~MotorNodeRuntime() = default;

std::uint64_t MotorNodeRuntime::now_us() const {
  return mode_ == Mode::kApplication ? app_->board.now_us() : clock_->us;
}

hw::sim::SimMotorBoard* MotorNodeRuntime::board() {
  return mode_ == Mode::kApplication ? &app_->board : nullptr;
}

void MotorNodeRuntime::reset(bool stay_in_bootloader) {
  ++resets_;
  app_.reset();
  bootloader_.reset();
  clock_->us = 0;
  hw::CanFrame stale{};
  while (can_->receive(stale)) {
    // A reset loses whatever the controller had received.
  }
  decision_ = boot::decide(*slot_, boot::kMotorDriverBoardId, stay_in_bootloader);
  if (decision_.run_application()) {
    // The parameter block is the application's: it may hold another node id than the
    // command line's; the stored one wins, as on the board.
    app_ = std::make_unique<Application>(*can_, *params_, options_, decision_.image.header.version);
    mode_ = Mode::kApplication;
  } else {
    bootloader_ = std::make_unique<boot::BootloaderNode>(*slot_, *can_, *clock_, options_.node_id,
                                                         boot::kMotorDriverBoardId,
                                                         options_.bootloader_version);
    mode_ = Mode::kBootloader;
  }
}

void MotorNodeRuntime::step_1ms() {
  if (mode_ == Mode::kApplication) {
    for (int k = 0; k < 20; ++k) {  // 20 PWM periods; the node polled at 10 kHz
      app_->board.run_periods(1);
      if (k % 2 == 1) app_->node.poll();
    }
    const motor_driver::NodeRequest request = app_->node.pending_request();
    if (request != motor_driver::NodeRequest::kNone) {
      reset(request == motor_driver::NodeRequest::kEnterBootloader);
    }
  } else if (mode_ == Mode::kBootloader) {
    for (int k = 0; k < 10; ++k) {  // polled every 100 us
      clock_->us += 100;
      bootloader_->poll();
      const int written = static_cast<int>(bootloader_->server().counters().blocks_written);
      if (options_.power_loss_after_blocks >= 0 && written >= options_.power_loss_after_blocks) {
        mode_ = Mode::kPoweredOff;
        options_.power_loss_after_blocks = -1;  // once: power comes back for good
        return;
      }
    }
    if (bootloader_->leave_requested()) {
      reset(false);
    }
  }
}

}  // namespace plantar::simnode
