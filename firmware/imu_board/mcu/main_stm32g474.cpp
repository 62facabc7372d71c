// The IMU board image on the STM32G474 (hw/mcu/stm32g474/imu_board.hpp; firmware/imu_board/
// README.md, "Board"): the unmodified ImuBoardNode (acquisition, filters, CAN node) on the G474
// port — SPI1 + chip-select decoder to the 13 MPU-9250s, FDCAN1 at 1/5 Mbit/s with BRS, TIM6
// calling on_cycle() every cycle_period_us(), parameters in the last flash pages.
//
// Interrupts: TIM6 (priority 1) runs one acquisition cycle and the node's CAN traffic. Main
// loop: the watchdog (kicked only while cycles advance) and the NodeControl "enter bootloader"
// request, which the board reads off the frames it hands to the node (BootRequestWatch: the
// IMU application itself has no bootloader request), then the "stay" flag and a reset.
#include <cstdint>

#include "plantar/boot/boot_flag.hpp"
#include "plantar/can/e2e.hpp"
#include "plantar/can/messages.hpp"
#include "plantar/hw/mcu/static_instance.hpp"
#include "plantar/hw/stm32g474/board.hpp"
#include "plantar/hw/stm32g474/imu_board.hpp"
#include "plantar/hw/stm32g474/node_filters.hpp"
#include "plantar/imu_board/config_defaults.hpp"
#include "plantar/imu_board/imu_board_node.hpp"
#include "plantar/node/can_port.hpp"

namespace {

namespace g4 = plantar::hw::stm32g474;
namespace ib = plantar::imu_board;
namespace can = plantar::can;
using plantar::hw::mcu::StaticInstance;

constexpr std::uint32_t kWatchdogTimeoutMs = 20u;
constexpr std::uint8_t kCyclePriority = 1u;
constexpr std::uint8_t kImuSlots = 13u;

// Passes every frame through; notes a valid NodeControl enter_bootloader for this node.
class BootRequestWatch final : public plantar::hw::CanController, public g4::StaticStorageOnly {
 public:
  BootRequestWatch(plantar::hw::CanController& inner, std::uint8_t node_id)
      : inner_(&inner), node_id_(node_id) {}
  bool send(const plantar::hw::CanFrame& f) override { return inner_->send(f); }
  bool receive(plantar::hw::CanFrame& f) override {
    if (!inner_->receive(f)) return false;
    if (f.id == (can::NodeControl::kInfo.base_id | node_id_)) {
      const can::Frame p = plantar::node::to_protocol(f);
      can::NodeControl m{};
      if (can::e2e_crc_ok(p) && can::decode(p, m).ok() &&
          m.command == can::Command::kEnterBootloader) {
        requested_ = true;
      }
    }
    return true;
  }
  plantar::hw::CanErrorState error_state() const override { return inner_->error_state(); }
  bool supports_fd() const override { return inner_->supports_fd(); }
  bool requested() const { return requested_; }

 private:
  plantar::hw::CanController* inner_;
  std::uint8_t node_id_;
  volatile bool requested_ = false;
};

StaticInstance<g4::Fdcan> g_can_storage;
StaticInstance<g4::ImuSpiBus> g_spi_bus_storage;
StaticInstance<g4::DecoderChipSelect> g_decoder_storage;
StaticInstance<plantar::hw::DecodedSpiMaster> g_spi_storage;
StaticInstance<g4::FlashPageStorage> g_storage_storage;
StaticInstance<g4::Tim2Clock> g_clock_storage;
StaticInstance<g4::Iwdg> g_watchdog_storage;
StaticInstance<BootRequestWatch> g_watch_storage;
StaticInstance<ib::ImuBoardNode> g_node_storage;

g4::Fdcan& g_can = g_can_storage.construct();
g4::ImuSpiBus& g_spi_bus = g_spi_bus_storage.construct();
g4::DecoderChipSelect& g_decoder = g_decoder_storage.construct(kImuSlots);
plantar::hw::DecodedSpiMaster& g_spi = g_spi_storage.construct(g_spi_bus, g_decoder);
g4::FlashPageStorage& g_storage = g_storage_storage.construct();
g4::Tim2Clock& g_clock = g_clock_storage.construct();
g4::Iwdg& g_watchdog = g_watchdog_storage.construct();
BootRequestWatch& g_watch =
    g_watch_storage.construct(g_can, static_cast<std::uint8_t>(ib::kDefaultConfig.node_id));
ib::ImuBoardNode& g_node = g_node_storage.construct(g_watch, g_spi, &g_storage, ib::kDefaultConfig);
volatile std::uint32_t g_cycles = 0;

}  // namespace

extern "C" void plantar_tim6_handler() {
  if (g4::Tim6Cycle::take_update()) {
    g_node.on_cycle(g_clock.now_us());
    g_cycles = g_cycles + 1u;
  }
}

int main() {
  const g4::ClockStatus clock = g4::configure_clock_tree();
  g4::install_vector_table();
  g_spi_bus.init();
  g_decoder.init();
  g_clock.init(clock.sysclk_hz);
  g4::rcc::kApb1Enr1.set(g4::rcc::kFdcanEn);
  g4::rcc::kCcipr.modify(g4::rcc::kFdcanSelMask, g4::rcc::kFdcanSelPclk1);
  g4::gpio_alternate(g4::gpio::Port::kA, 11u, 9u);
  g4::gpio_alternate(g4::gpio::Port::kA, 12u, 9u);
  const g4::NodeFilters filters =
      g4::node_filters(static_cast<std::uint8_t>(g_node.config().node_id), false);
  g4::FdcanSettings settings{};
  settings.kernel_clock_hz = clock.sysclk_hz;
  filters.apply(settings);
  (void)g_can.init(settings);
  (void)g_node.start(g_clock.now_us());  // probes the IMUs, loads the stored parameters
  g_watchdog.start(kWatchdogTimeoutMs);
  static g4::Tim6Cycle cycle;
  cycle.start(clock.sysclk_hz, g_node.cycle_period_us(), kCyclePriority);
  std::uint32_t seen = g_cycles;
  for (;;) {
    if (g_watch.requested()) {
      plantar::boot::request_bootloader(static_cast<std::uint32_t>(g_node.config().node_id));
      g4::system_reset();
    }
    const std::uint32_t now = g_cycles;
    if (now != seen) {
      g_watchdog.kick();
      seen = now;
    }
  }
}
