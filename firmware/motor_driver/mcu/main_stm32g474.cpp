// The motor-driver image for the STM32G474 board (hw/mcu/stm32g474/board.hpp), CAN FD.
//
// Interrupts (the moteus split, DESIGN.md §8):
//   ADC1_2 (priority 0): the end of the injected sequences that TIM1's peak started — read the
//     currents and the encoder frames started last period, check nFAULT, MotorDriver's period
//     step, the compare registers; every joint_rate_divider periods it pends the joint handler.
//   joint handler (software interrupt on the unused TIM7_DAC vector, priority 4): the 1 kHz node
//     service — FDCAN RX FIFO drained into the node (commands, controls, parameters), feedback,
//     status and heartbeat out, the gate driver's status registers read when nFAULT fell.
//   main loop: the watchdog (kicked only while both handlers keep running) and reboots.
// Note: MotorDriver::on_pwm_period (firmware/motor_driver, application code) still runs its
// joint loop inside its period step every joint_rate_divider periods; moving that computation
// into the joint handler needs a split of that API (see hw/mcu/stm32g474/README.md).
//
// Start-up: the board latches a BoardFault (bad current offsets, gate-driver fault, ADC dead):
// the bridge then stays off until reset, whatever the node asks.
//
// PLANTAR_QEMU_TIMING: the same handlers on QEMU's netduinoplus2 (an F405) with every G474
// register access going to a register file (qemu_register_file.hpp): instruction counts only.
#include <cstdint>

#include "plantar/boot/boot_flag.hpp"
#include "plantar/hw/mcu/static_instance.hpp"
#include "plantar/hw/stm32g474/board.hpp"
#include "plantar/hw/stm32g474/node_filters.hpp"
#include "plantar/motor_driver/can_node.hpp"
#include "plantar/motor_driver/config_defaults.hpp"
#include "plantar/motor_driver/motor_driver.hpp"

#if defined(PLANTAR_QEMU_TIMING)
#include "plantar/hw/mcu/instruction_counter.hpp"
#include "plantar/hw/mcu/semihost.hpp"
#include "plantar/hw/stm32g474/qemu_register_file.hpp"
#endif

namespace {

namespace md = plantar::motor_driver;
namespace g4 = plantar::hw::stm32g474;
using plantar::hw::MotorSensorSample;
using plantar::hw::PwmCommand;
using plantar::hw::mcu::StaticInstance;

constexpr std::uint32_t kWatchdogTimeoutMs = 20u;
constexpr std::uint8_t kCurrentPriority = 0u;
constexpr std::uint8_t kJointPriority = 4u;

#if defined(PLANTAR_QEMU_TIMING)
// PLANTAR_QEMU_START_FAULT: the bring-up check of a start-up fault instead of the timing run —
// 1: phase B's current sensor reads 2300 counts at zero current (252 off mid-scale), 3: the
// gate driver reports FAULT | UVLO. The bridge must stay off whatever the drive is told.
#if !defined(PLANTAR_QEMU_START_FAULT)
#define PLANTAR_QEMU_START_FAULT 0
#endif
constexpr std::uint16_t kPhaseBCounts = PLANTAR_QEMU_START_FAULT == 1 ? 2300u : 2048u;
constexpr std::uint16_t kDrvFaultStatus = PLANTAR_QEMU_START_FAULT == 3 ? 0x480u : 0u;
StaticInstance<g4::QemuRegisterFile> g_registers_storage;
g4::QemuRegisterFile& g_registers = g_registers_storage.construct(kPhaseBCounts, kDrvFaultStatus);
#endif
StaticInstance<g4::MotorBoard> g_board_storage;
StaticInstance<md::MotorDriver> g_driver_storage;
StaticInstance<md::MotorDriverNode> g_node_storage;
md::MotorDriverConfig g_config = md::kDefaultConfig;
g4::MotorBoard& g_board = g_board_storage.construct();
md::MotorDriver& g_driver = g_driver_storage.construct(g_config);
md::MotorDriverNode& g_node =
    g_node_storage.construct(g_driver, g_config, md::kDefaultConfig, g_board.can, g_board.storage,
                             g_board.clock, md::kFirmwareVersion);
MotorSensorSample g_sample{};
PwmCommand g_last_command{};
volatile std::uint32_t g_periods = 0;
volatile std::uint32_t g_joint_runs = 0;
volatile std::uint32_t g_joint_overruns = 0;  // the joint handler had not finished its last run
volatile bool g_joint_pending = false;
bool g_gate_status_read = false;
g4::GateDriverStatus g_gate_status{};

#if defined(PLANTAR_QEMU_TIMING)
// Instruction counts of one handler: each call's SysTick ticks, less the register file's extra
// cost over a native load/store (measured before the run) times the call's reads and writes.
struct IsrTiming {
  std::uint64_t sum = 0, max = 0, raw_max = 0;
  std::uint32_t calls = 0, accesses_max = 0;
  std::uint64_t t0 = 0;
  std::uint32_t r0 = 0, w0 = 0;
  static inline std::uint64_t read_extra_x1000 = 0, write_extra_x1000 = 0;
  void enter() {
    r0 = g_registers.reads();
    w0 = g_registers.writes();
    t0 = plantar::hw::mcu::InstructionCounter::ticks();
  }
  void leave() {
    const std::uint64_t ticks = plantar::hw::mcu::InstructionCounter::ticks() - t0;
    const std::uint32_t r = g_registers.reads() - r0;
    const std::uint32_t w = g_registers.writes() - w0;
    const std::uint64_t raw =
        ticks * 1000000000ull / plantar::hw::mcu::InstructionCounter::clock_hz();
    const std::uint64_t extra = (r * read_extra_x1000 + w * write_extra_x1000) / 1000u;
    const std::uint64_t net = raw > extra ? raw - extra : 0u;
    sum += net;
    max = net > max ? net : max;
    raw_max = raw > raw_max ? raw : raw_max;
    accesses_max = r + w > accesses_max ? r + w : accesses_max;
    ++calls;
  }
};
IsrTiming g_current_timing;
IsrTiming g_joint_timing;
// MotorDriver::on_pwm_period alone (application code, no register access), split by whether
// the joint loop ran in that period: what of the handler is the application's.
IsrTiming g_step_current_only;
IsrTiming g_step_with_joint_loop;
std::uint32_t g_synthetic = 0;
// A joint turning slowly at rest: motor encoder +2 counts per period, output through 36:1.
void synthesise(MotorSensorSample& s) {
  const std::uint32_t k = g_synthetic++;
  s.motor_encoder_counts = (2u * k) & 0x3FFFu;
  s.output_encoder_counts = ((2u * k) / 9u) & 0xFFFFu;
  s.motor_encoder_valid = true;
  s.output_encoder_valid = true;
  s.bus_voltage_counts = 3276u;
  s.temperature_counts = 1331u;
}
// Pass 1 times the handlers, pass 2 only the application's step inside (so neither pass's
// brackets are inside the other's figure).
enum class TimingPass : std::uint8_t { kOff, kHandlers, kApplicationStep };
TimingPass g_pass = TimingPass::kOff;
#define PLANTAR_TIMED(timing, enter_or_leave) \
  if (g_pass == TimingPass::kHandlers) timing.enter_or_leave()
#define PLANTAR_TIMED_STEP(timing, enter_or_leave) \
  if (g_pass == TimingPass::kApplicationStep) timing.enter_or_leave()
#else
#define PLANTAR_TIMED(timing, enter_or_leave)
#define PLANTAR_TIMED_STEP(timing, enter_or_leave)
#endif

bool next_sequence_done() {
  // JEOS set again at the end of the handler: the next period's conversions are in (overrun).
  return g4::reg(g4::base::kAdc1, g4::adc::kIsr).any(g4::adc::kJeos);
}

}  // namespace

extern "C" void plantar_adc12_handler() {
  PLANTAR_TIMED(g_current_timing, enter);
  const bool sampled = g_board.sample(g_sample);
#if defined(PLANTAR_QEMU_TIMING)
  synthesise(g_sample);
#endif
  if (!sampled) {
    g_driver.report_deadline_overrun();
  }
  if (g_board.gate_driver.fault_pin_low()) {
    g_board.latch(g4::BoardFault::kGateDriverFault);  // bridge off now; registers in the joint run
  }
#if defined(PLANTAR_QEMU_TIMING)
  // on_pwm_period counts the period first, then runs the joint loop when the count divides.
  const bool joint_period = ((g_driver.status().periods + 1u) %
                             static_cast<std::uint64_t>(g_config.joint_rate_divider)) == 0u;
  IsrTiming& step = joint_period ? g_step_with_joint_loop : g_step_current_only;
  PLANTAR_TIMED_STEP(step, enter);
#endif
  g_last_command = g_driver.on_pwm_period(g_sample);
#if defined(PLANTAR_QEMU_TIMING)
  PLANTAR_TIMED_STEP(step, leave);
#endif
  g_board.pwm.apply(g_last_command);
  const std::uint32_t periods = g_periods + 1u;
  g_periods = periods;
  if (periods % static_cast<std::uint32_t>(g_config.joint_rate_divider) == 0u) {
    if (g_joint_pending) {
      g_joint_overruns = g_joint_overruns + 1u;
    }
    g_joint_pending = true;
    g4::pend_irq(g4::irq::kJointLoopSoftware);
  }
  const bool late = next_sequence_done();
#if !defined(PLANTAR_QEMU_TIMING)
  if (late) {
    g_driver.report_deadline_overrun();
  }
#else
  (void)late;  // the register file holds JEOS set
#endif
  PLANTAR_TIMED(g_current_timing, leave);
}

extern "C" void plantar_joint_loop_handler() {
  PLANTAR_TIMED(g_joint_timing, enter);
  g_node.poll();
  if (g_board.fault() == g4::BoardFault::kGateDriverFault && !g_gate_status_read) {
    g_gate_status = g_board.gate_driver.read_status();  // the fault registers, once
    g_gate_status_read = true;
  }
  g_joint_runs = g_joint_runs + 1u;
  g_joint_pending = false;
  PLANTAR_TIMED(g_joint_timing, leave);
}

namespace {

g4::BoardStatus bring_up() {
  const g4::BoardStatus status = g_board.init(g4::MotorBoardSettings{});
  (void)g_node.boot();  // stored parameters (the node id) before the filters are set
  const g4::NodeFilters filters = g4::node_filters(g_node.node_id());
  g4::FdcanSettings can{};
  filters.apply(can);
  (void)g_board.start_can(can);
  g4::enable_irq(g4::irq::kJointLoopSoftware, kJointPriority);
  g4::enable_irq(g4::irq::kAdc12, kCurrentPriority);
  return status;
}

#if !defined(PLANTAR_QEMU_TIMING)

int firmware_main() {
  (void)bring_up();
  g_board.watchdog.start(kWatchdogTimeoutMs);
  std::uint32_t seen_periods = g_periods;
  std::uint32_t seen_joint = g_joint_runs;
  for (;;) {
    if (g_node.pending_request() != md::NodeRequest::kNone) {
#if defined(PLANTAR_BEHIND_BOOTLOADER)
      if (g_node.pending_request() == md::NodeRequest::kEnterBootloader) {
        plantar::boot::request_bootloader(g_node.node_id());
      }
#endif
      g4::system_reset();
    }
    const std::uint32_t p = g_periods;
    const std::uint32_t j = g_joint_runs;
    if (p != seen_periods && j != seen_joint) {  // both handlers alive
      g_board.watchdog.kick();
      seen_periods = p;
      seen_joint = j;
    }
  }
}

#else  // PLANTAR_QEMU_TIMING

void print_value(const char* name, std::uint64_t value) {
  plantar::hw::mcu::report_value("g474_timing: ", name, value);
}

// Extra instructions of one register-file read and write over a native volatile load and store
// (the same loop around each), x1000.
void measure_register_file_overhead() {
  constexpr std::uint32_t kN = 4000u;
  static volatile std::uint32_t native_word = 0;
  using plantar::hw::mcu::InstructionCounter;
  auto instructions_x1000 = [](std::uint64_t ticks) {
    return ticks * 1000000000ull / InstructionCounter::clock_hz() * 1000u / kN;
  };
  std::uint64_t t = InstructionCounter::ticks();
  for (std::uint32_t i = 0; i < kN; ++i) (void)g4::tim1::kCcr1.read();
  const std::uint64_t file_read = instructions_x1000(InstructionCounter::ticks() - t);
  t = InstructionCounter::ticks();
  for (std::uint32_t i = 0; i < kN; ++i) (void)native_word;
  const std::uint64_t native_read = instructions_x1000(InstructionCounter::ticks() - t);
  t = InstructionCounter::ticks();
  for (std::uint32_t i = 0; i < kN; ++i) g4::tim1::kCcr1.write(i);
  const std::uint64_t file_write = instructions_x1000(InstructionCounter::ticks() - t);
  t = InstructionCounter::ticks();
  for (std::uint32_t i = 0; i < kN; ++i) native_word = i;
  const std::uint64_t native_write = instructions_x1000(InstructionCounter::ticks() - t);
  IsrTiming::read_extra_x1000 = file_read > native_read ? file_read - native_read : 0u;
  IsrTiming::write_extra_x1000 = file_write > native_write ? file_write - native_write : 0u;
}

bool run_periods(std::uint32_t count, std::uint32_t command_every, const md::JointReference& ref) {
  for (std::uint32_t i = 0; i < count; ++i) {
    if (command_every != 0u && i % command_every == 0u) (void)g_driver.command(ref);
    const std::uint32_t before = g_periods;
    g_registers.set_tim2_count(before * 50u);  // 50 us per 20 kHz period
    g4::pend_irq(g4::irq::kAdc12);             // what the end of the ADC sequence does on the board
    for (std::uint32_t polls = 0; g_periods == before || g_joint_pending; ++polls) {
      if (polls > 1000000u) return false;
    }
  }
  return true;
}

// A start-up fault latched: the drive may be enabled and commanded, the bridge stays off (MOE
// clear, INLx low) and the board keeps the fault's stable code.
int start_fault_check(const g4::BoardStatus& status) {
  const auto expected = static_cast<g4::BoardFault>(PLANTAR_QEMU_START_FAULT);
  bool ok = status.fault == expected && g_board.pwm.inhibited();
  const md::JointReference hold{0.3f, 0.0f, 0.0f};
  ok = g_driver.control(md::NodeControl::kShutdown) == md::ControlResult::kAccepted && ok;
  ok = g_driver.control(md::NodeControl::kEnable) == md::ControlResult::kAccepted && ok;
  ok = run_periods(400u, 100u, hold) && ok;
  const bool moe = g4::tim1::kBdtr.any(g4::tim1::kMoe);
  print_value("driver_asked_for_bridge", g_last_command.bridge_enabled ? 1u : 0u);
  print_value("driver_first_fault", static_cast<unsigned>(g_driver.status().first_fault));
  print_value("tim1_moe", moe ? 1u : 0u);
  ok = ok && !moe && g_board.fault() == expected;
  plantar::hw::mcu::semihost_write(ok ? "g474_start_fault: bridge stayed off, PASS\n"
                                      : "g474_start_fault: FAIL\n");
  return ok ? 0 : 1;
}

int timing_main() {
  g4::set_mmio_bus(&g_registers);
  plantar::hw::mcu::InstructionCounter::start();
  measure_register_file_overhead();
  const g4::BoardStatus status = bring_up();
  print_value("board_fault", static_cast<unsigned>(status.fault));
  if (PLANTAR_QEMU_START_FAULT != 0) {
    return start_fault_check(status);
  }
  bool ok = status.fault == g4::BoardFault::kNone;
  const md::JointReference hold{0.3f, 0.0f, 0.0f};
  ok = run_periods(200u, 0u, hold) && ok;  // disabled (coast): not timed
  ok = g_driver.control(md::NodeControl::kShutdown) == md::ControlResult::kAccepted && ok;
  ok = g_driver.control(md::NodeControl::kEnable) == md::ControlResult::kAccepted && ok;
  g_pass = TimingPass::kHandlers;
  ok = run_periods(4000u, 100u, hold) && ok;  // enabled, commanded every 5 ms
  g_pass = TimingPass::kApplicationStep;
  ok = run_periods(4000u, 100u, hold) && ok;
  g_pass = TimingPass::kOff;
  const md::DriverStatus st = g_driver.status();
  ok = ok && st.state == md::DriveState::kOperationEnabled && st.latched_faults == 0u &&
       g_last_command.bridge_enabled;
  print_value("current_isr_calls", g_current_timing.calls);
  print_value("current_isr_mean_instructions", g_current_timing.sum / g_current_timing.calls);
  print_value("current_isr_max_instructions", g_current_timing.max);
  print_value("current_isr_max_instructions_with_register_file", g_current_timing.raw_max);
  print_value("current_isr_max_register_accesses", g_current_timing.accesses_max);
  print_value("app_step_current_only_mean_instructions",
              g_step_current_only.sum / g_step_current_only.calls);
  print_value("app_step_current_only_max_instructions", g_step_current_only.max);
  print_value("app_step_with_joint_loop_mean_instructions",
              g_step_with_joint_loop.sum / g_step_with_joint_loop.calls);
  print_value("app_step_with_joint_loop_max_instructions", g_step_with_joint_loop.max);
  print_value("joint_isr_calls", g_joint_timing.calls);
  print_value("joint_isr_mean_instructions", g_joint_timing.sum / g_joint_timing.calls);
  print_value("joint_isr_max_instructions", g_joint_timing.max);
  print_value("joint_isr_max_instructions_with_register_file", g_joint_timing.raw_max);
  print_value("joint_isr_max_register_accesses", g_joint_timing.accesses_max);
  print_value("register_file_read_extra_instructions_x1000", IsrTiming::read_extra_x1000);
  print_value("register_file_write_extra_instructions_x1000", IsrTiming::write_extra_x1000);
  print_value("joint_overruns", g_joint_overruns);
  const std::uint64_t current_max = g_current_timing.max;
  const std::uint64_t joint_max = g_joint_timing.max;
  using plantar::hw::mcu::report_instructions;
  report_instructions("g474_current_isr_mean", g_current_timing.sum / g_current_timing.calls);
  report_instructions("g474_current_isr_max", current_max);
  report_instructions("g474_joint_isr_mean", g_joint_timing.sum / g_joint_timing.calls);
  report_instructions("g474_joint_isr_max", joint_max);
  // Bars (issue 28): current-loop ISR <= 1500 instructions, joint ISR <= 2000, worst call.
  const bool bars = current_max <= 1500u && joint_max <= 2000u;
  plantar::hw::mcu::semihost_write(ok ? "g474_timing: control path PASS\n"
                                      : "g474_timing: control path FAIL\n");
  plantar::hw::mcu::semihost_write(bars ? "g474_timing: bars PASS\n" : "g474_timing: bars FAIL\n");
#if defined(PLANTAR_TIMING_BARS)
  return ok && bars ? 0 : 1;
#else
  return ok ? 0 : 1;  // the arm test: the control path runs right; the bars are the bench's
#endif
}

#endif

}  // namespace

#if defined(PLANTAR_QEMU_TIMING)
extern "C" void plantar_g474_after_fault() {
  plantar::hw::mcu::semihost_exit(135);
}
#endif

int main() {
#if defined(PLANTAR_QEMU_TIMING)
  return timing_main();
#else
  return firmware_main();
#endif
}
