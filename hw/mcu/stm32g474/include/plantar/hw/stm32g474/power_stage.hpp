// The G474 motor driver's power stage: TIM1 PWM, ADC1+ADC2 sampling at the PWM centre, the
// current-sensor offset calibration and the board's stable start-up fault codes.
//
// TIM1 runs centre-aligned (RM0440 §28.3.3): f_pwm = f_tim / (2 ARR). Phases on CH1..CH3 in PWM
// mode 1 (high side on while CNT < CCR); CH4 in PWM mode 2 with CCR4 = ARR - 1 makes OC4REF rise
// at the counter's peak, the centre of the low-side on-time where the shunt amplifiers read the
// phase currents, and OC4REF is TRGO (CR2.MMS = 111). Both ADCs start their injected sequences
// on that edge at once (dual injected simultaneous mode, §21.4.30): ADC1 phase A, ADC2 phase B
// in the same instant, then phase C / bus voltage, then temperature / bus voltage again. The
// end of ADC1's sequence (JEOS) is the current-loop interrupt.
//
// The gate driver is a DRV8323 in 3x PWM mode (SLVSDJ3 §8.3.1.2): INHx carry TIM1's PWM, INLx
// are enables (low = phase high impedance) and the DRV8323 inserts the dead time itself.
#pragma once

#include <cstdint>

#include "plantar/hw/motor_io.hpp"
#include "plantar/hw/stm32g474/registers.hpp"

namespace plantar::hw::stm32g474 {

// Start-up and runtime faults of the board. Stable numbers (they go into logs and the lead's
// fault list): never renumber, only append.
enum class BoardFault : std::uint8_t {
  kNone = 0,
  kCurrentOffsetOutOfRange = 1,  // a phase's zero-current reading outside the accepted band
  kCurrentOffsetNoSamples = 2,   // the ADC produced no conversions during calibration
  kGateDriverFault = 3,          // DRV8323 nFAULT low or FAULT bit set (registers kept)
  kGateDriverNoAnswer = 4,       // DRV8323 registers do not read back what was written
  kAdcNotReady = 5,              // ADRDY or the calibration never completed
};

struct PwmPins {  // the DRV8323's INLx enables (GPIO outputs)
  gpio::Port port = gpio::Port::kC;
  unsigned inl[3] = {6u, 7u, 8u};
};

class Tim1Pwm final : public PwmTimer, public StaticStorageOnly {
 public:
  // Configures TIM1 (stopped, MOE = 0, INLx low: all phases high impedance).
  void init(std::uint32_t timer_clock_hz, std::uint32_t pwm_hz, const PwmPins& pins = {});
  void start();  // CEN: PWM and the ADC trigger run; the bridge stays off until apply() enables it
  // The handler is not used: the ADC's end of sequence is this board's period interrupt.
  void set_update_handler(UpdateHandler handler, void* context) override;
  void apply(const PwmCommand& command) override;
  std::uint32_t frequency_Hz() const override { return frequency_hz_; }
  // A latched board fault keeps the bridge off whatever apply() is asked (cleared only by reset).
  void inhibit() { inhibited_ = true; }
  bool inhibited() const { return inhibited_; }
  std::uint32_t auto_reload() const { return arr_; }

  static std::uint32_t compare_for_duty(float duty, std::uint32_t arr);

 private:
  void set_bridge(bool on);
  PwmPins pins_{};
  std::uint32_t arr_ = 1u;
  std::uint32_t frequency_hz_ = 0u;
  bool bridge_on_ = false;
  bool inhibited_ = false;
};

// ADC channels of the board (RM0440 §21.4.9 / datasheet DS12288 Table 13 pin map).
struct AdcChannels {
  std::uint32_t adc1[3] = {1u, 3u, 4u};  // PA0 phase A, PA2 phase C, PA3 winding temperature
  std::uint32_t adc2[3] = {2u, 3u, 3u};  // PA1 phase B, PA6 bus voltage (twice)
};

struct CurrentOffsets {
  std::uint16_t counts[3] = {2048u, 2048u, 2048u};
};

class DualInjectedAdc final : public MotorAdc, public StaticStorageOnly {
 public:
  // Powers up, calibrates (ADCAL, single-ended) and enables both ADCs, sets the dual mode and
  // the injected sequences, arms them on TIM1_TRGO; the ADC1 JEOS interrupt enabled in the ADC.
  // polls bounds each wait; delay_loops the voltage regulator's start-up (>= 20 us, §21.4.6).
  BoardFault init(const AdcChannels& channels = {}, std::uint32_t polls = 100000u,
                  std::uint32_t delay_loops = 4000u);
  // Reads this period's sequences (from the JEOS interrupt): false if either ADC has not
  // finished (then the sample keeps its previous ADC fields). Offsets applied: the application
  // sees 2048 counts at zero current, as it assumes.
  void read(MotorSensorSample& sample) override;
  bool last_read_complete() const { return complete_; }
  std::uint32_t incomplete_reads() const { return incomplete_; }

  // Raw phase readings of this period without offsets (the calibration's input).
  bool read_raw_phases(std::uint16_t (&counts)[3]);
  void set_offsets(const CurrentOffsets& o) { offsets_ = o; }
  const CurrentOffsets& offsets() const { return offsets_; }

  static std::uint16_t apply_offset(std::uint16_t raw, std::uint16_t offset);

 private:
  CurrentOffsets offsets_{};
  bool complete_ = false;
  std::uint32_t incomplete_ = 0;
};

// Current-sensor offset calibration with the bridge off (no current can flow): the mean of
// `samples` conversions per phase, each accepted only within tolerance of mid-scale.
struct OffsetCalibrationSettings {
  std::uint32_t samples = 256u;             // 12.8 ms at 20 kHz
  std::uint16_t mid_scale = 2048u;          // DRV8323 CSA at VREF/2 (VREF_DIV = 1)
  std::uint16_t tolerance_counts = 150u;    // +-3.7 % of full scale
  std::uint32_t polls_per_sample = 20000u;  // > one PWM period of JEOS polling
};

struct OffsetCalibrationResult {
  BoardFault fault = BoardFault::kNone;
  CurrentOffsets offsets{};
  std::uint8_t worst_phase = 0;  // the phase that failed (or the farthest from mid-scale)
};

// Pure part (tested on the host with recorded numbers): the decision from the sums.
OffsetCalibrationResult judge_offsets(const std::uint32_t (&sums)[3], std::uint32_t samples,
                                      const OffsetCalibrationSettings& s);
// Board part: polls ADC1's JEOS (interrupt not yet enabled in the NVIC) while TIM1 runs.
OffsetCalibrationResult calibrate_current_offsets(DualInjectedAdc& adc,
                                                  const OffsetCalibrationSettings& s = {});

}  // namespace plantar::hw::stm32g474
