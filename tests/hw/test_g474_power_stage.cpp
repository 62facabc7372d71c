// TIM1, the dual injected ADC with its offset calibration and the DRV8323 bring-up of the G474
// port against the RM0440 / SLVSDJ3 models (power_stage_model.hpp). Register values below are
// composed by hand from the manuals' field layouts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "model_bus.hpp"
#include "plantar/hw/stm32g474/power_stage.hpp"
#include "plantar/hw/stm32g474/spi_devices.hpp"
#include "power_stage_model.hpp"

namespace {

namespace g4 = plantar::hw::stm32g474;
using plantar::hw::MotorSensorSample;
using plantar::hw::PwmCommand;
using plantar::test::hw::Drv8323Model;
using plantar::test::hw::ModelAdapter;
using plantar::test::hw::ModelBus;
using plantar::test::hw::PowerStageModel;

constexpr std::uintptr_t kGpioCBsrr = 0x48000800u + 0x18u;
constexpr std::uintptr_t kGpioBIdr = 0x48000400u + 0x10u;

struct Rig {
  ModelBus bus;
  PowerStageModel stage;
  Drv8323Model drv;
  ModelAdapter<PowerStageModel> a1{stage};
  ModelAdapter<Drv8323Model> a2{drv};
  g4::Tim1Pwm pwm;
  g4::DualInjectedAdc adc;
  Rig() {
    bus.attach(a1);
    bus.attach(a2);
    bus.write32(kGpioBIdr, 1u << 11);  // nFAULT high (no fault)
  }
  void inputs(std::uint16_t a, std::uint16_t b, std::uint16_t c) {
    stage.set_input(0, 1, a);     // ADC1 IN1 phase A
    stage.set_input(1, 2, b);     // ADC2 IN2 phase B
    stage.set_input(0, 3, c);     // ADC1 IN3 phase C
    stage.set_input(1, 3, 3000);  // ADC2 IN3 bus voltage
    stage.set_input(0, 4, 1331);  // ADC1 IN4 temperature
  }
};

TEST(G474PowerStage, Tim1RegistersFor20kHzCentreAlignedWithPeakTrigger) {
  Rig rig;
  rig.pwm.init(170000000u, 20000u);
  // ARR = 170 MHz / (2 x 20 kHz) = 4250
  EXPECT_EQ(rig.stage.tim1(0x2C), 4250u);
  EXPECT_EQ(rig.pwm.frequency_Hz(), 20000u);
  // CCMR1: OC1M 0110 << 4 | OC1PE << 3 | OC2M 0110 << 12 | OC2PE << 11 = 0x6868
  EXPECT_EQ(rig.stage.tim1(0x18), 0x6868u);
  // CCMR2: OC3 PWM 1 (0x68) | OC4M 0111 << 12 | OC4PE << 11 = 0x7868
  EXPECT_EQ(rig.stage.tim1(0x1C), 0x7868u);
  EXPECT_EQ(rig.stage.tim1(0x40), 4249u) << "CCR4 = ARR - 1";
  EXPECT_EQ(rig.stage.tim1(0x20), 0x111u) << "CC1E, CC2E, CC3E";
  EXPECT_EQ(rig.stage.tim1(0x04) & 0x70u, 0x70u) << "MMS = OC4REF";
  EXPECT_EQ(rig.stage.tim1(0x00), 0xA0u) << "CMS = 01, ARPE; not started";
  EXPECT_EQ(rig.stage.tim1(0x44) & 0x8000u, 0u) << "MOE off";
  EXPECT_EQ(rig.bus.plain(kGpioCBsrr), (1u << 22) | (1u << 23) | (1u << 24)) << "INL low";
}

TEST(G474PowerStage, ApplyWritesComparesAndGatesTheBridge) {
  Rig rig;
  rig.pwm.init(170000000u, 20000u);
  rig.pwm.apply(PwmCommand{{0.25f, 1.5f, std::nanf("")}, true});
  EXPECT_EQ(rig.stage.tim1(0x34), 1063u) << "0.25 x 4250 = 1062.5, rounded";
  EXPECT_EQ(rig.stage.tim1(0x38), 4250u) << "clamped to 100 %";
  EXPECT_EQ(rig.stage.tim1(0x3C), 0u) << "NaN to 0 %";
  EXPECT_NE(rig.stage.tim1(0x44) & 0x8000u, 0u) << "MOE on";
  EXPECT_EQ(rig.bus.plain(kGpioCBsrr), (1u << 6) | (1u << 7) | (1u << 8)) << "INL high";
  rig.pwm.inhibit();
  rig.pwm.apply(PwmCommand{{0.5f, 0.5f, 0.5f}, true});
  EXPECT_EQ(rig.stage.tim1(0x44) & 0x8000u, 0u) << "a latched board fault keeps it off";
}

TEST(G474PowerStage, AdcSequencesAndDualModeRegisters) {
  Rig rig;
  ASSERT_EQ(rig.adc.init(), g4::BoardFault::kNone);
  // Common CCR: CKMODE 11 << 16 | DUAL 00101
  EXPECT_EQ(rig.stage.common(0x08), 0x30005u);
  // ADC1 JSQR: JL 2 | JEXTSEL 0 | JEXTEN 01 << 7 | JSQ1 1 << 9 | JSQ2 3 << 15 | JSQ3 4 << 21
  EXPECT_EQ(rig.stage.adc(0, 0x4C), 0x00818282u);
  // ADC2 JSQR: JL 2 | JSQ1 2 << 9 | JSQ2 3 << 15 | JSQ3 3 << 21 (trigger from the master)
  EXPECT_EQ(rig.stage.adc(1, 0x4C), 0x00618402u);
  EXPECT_EQ(rig.stage.adc(0, 0x04), 1u << 6) << "JEOS interrupt enabled on the master";
}

TEST(G474PowerStage, OnePeakSamplesBothAdcsAndAppliesOffsets) {
  Rig rig;
  rig.pwm.init(170000000u, 20000u);
  ASSERT_EQ(rig.adc.init(), g4::BoardFault::kNone);
  rig.inputs(2100, 2000, 2048);
  MotorSensorSample s{};
  rig.adc.read(s);
  EXPECT_FALSE(rig.adc.last_read_complete()) << "no trigger yet";
  EXPECT_FALSE(rig.stage.trigger()) << "TIM1 not running: no TRGO";
  rig.pwm.start();
  ASSERT_TRUE(rig.stage.trigger());
  g4::CurrentOffsets o;
  o.counts[0] = 2100;  // phase A reads 2100 at zero current
  o.counts[1] = 1990;
  o.counts[2] = 2048;
  rig.adc.set_offsets(o);
  rig.adc.read(s);
  ASSERT_TRUE(rig.adc.last_read_complete());
  EXPECT_EQ(s.current_counts[0], 2048u);
  EXPECT_EQ(s.current_counts[1], 2000u - 1990u + 2048u);
  EXPECT_EQ(s.current_counts[2], 2048u);
  EXPECT_EQ(s.bus_voltage_counts, 3000u);
  EXPECT_EQ(s.temperature_counts, 1331u);
  rig.adc.read(s);
  EXPECT_FALSE(rig.adc.last_read_complete()) << "JEOS cleared by the read";
}

TEST(G474PowerStage, OffsetCalibrationAcceptsAndRefuses) {
  Rig rig;
  rig.pwm.init(170000000u, 20000u);
  ASSERT_EQ(rig.adc.init(), g4::BoardFault::kNone);
  rig.stage.auto_trigger_every(5);
  rig.inputs(2100, 1990, 2048);
  EXPECT_EQ(g4::calibrate_current_offsets(rig.adc).fault, g4::BoardFault::kCurrentOffsetNoSamples)
      << "TIM1 stopped: no conversions";
  rig.pwm.start();
  g4::OffsetCalibrationResult r = g4::calibrate_current_offsets(rig.adc);
  EXPECT_EQ(r.fault, g4::BoardFault::kNone);
  EXPECT_EQ(r.offsets.counts[0], 2100u);
  EXPECT_EQ(r.offsets.counts[1], 1990u);
  EXPECT_EQ(r.offsets.counts[2], 2048u);
  EXPECT_EQ(rig.stage.triggers(), 256u);
  rig.inputs(2048, 2300, 2048);  // phase B 252 counts off: a broken amplifier or a current
  r = g4::calibrate_current_offsets(rig.adc);
  EXPECT_EQ(r.fault, g4::BoardFault::kCurrentOffsetOutOfRange);
  EXPECT_EQ(r.worst_phase, 1u);
  EXPECT_EQ(static_cast<int>(g4::BoardFault::kCurrentOffsetOutOfRange), 1) << "stable code";
}

TEST(G474PowerStage, JudgeOffsetsAtTheBandEdge) {
  const g4::OffsetCalibrationSettings s{};
  const std::uint32_t inside[3] = {(2048u + 150u) * 4u, 2048u * 4u, (2048u - 150u) * 4u};
  EXPECT_EQ(g4::judge_offsets(inside, 4, s).fault, g4::BoardFault::kNone);
  const std::uint32_t outside[3] = {2048u * 4u, 2048u * 4u, (2048u - 151u) * 4u};
  const auto r = g4::judge_offsets(outside, 4, s);
  EXPECT_EQ(r.fault, g4::BoardFault::kCurrentOffsetOutOfRange);
  EXPECT_EQ(r.worst_phase, 2u);
  EXPECT_EQ(g4::judge_offsets(inside, 0, s).fault, g4::BoardFault::kCurrentOffsetNoSamples);
}

TEST(G474PowerStage, Drv8323BringUpWritesAndChecksItsRegisters) {
  Rig rig;
  g4::Drv8323 drv;
  const g4::GateDriverStatus st = drv.init({}, 10);
  EXPECT_EQ(st.fault, g4::BoardFault::kNone);
  EXPECT_EQ(rig.drv.reg(2), 0x020u) << "Driver Control: PWM_MODE 01 (3x)";
  EXPECT_EQ(rig.drv.reg(6), 0x283u) << "CSA Control: VREF_DIV | gain 20 V/V | SEN_LVL 11";
  EXPECT_EQ(rig.drv.frames(), 6u) << "2 writes, 2 read-backs, 2 status reads";
}

TEST(G474PowerStage, Drv8323FaultsKeepStableCodes) {
  {
    Rig rig;
    rig.drv.set_register(0, (1u << 10) | (1u << 7));  // FAULT | UVLO
    g4::Drv8323 drv;
    const g4::GateDriverStatus st = drv.init({}, 10);
    EXPECT_EQ(st.fault, g4::BoardFault::kGateDriverFault);
    EXPECT_EQ(st.fault_status_1, 0x480u) << "the raw register kept for the report";
  }
  {
    Rig rig;
    rig.drv.set_dead(true);
    g4::Drv8323 drv;
    EXPECT_EQ(drv.init({}, 10).fault, g4::BoardFault::kGateDriverNoAnswer);
  }
  {
    Rig rig;
    rig.bus.write32(kGpioBIdr, 0u);  // nFAULT pulled low
    g4::Drv8323 drv;
    const g4::GateDriverStatus st = drv.init({}, 10);
    EXPECT_EQ(st.fault, g4::BoardFault::kGateDriverFault);
    EXPECT_TRUE(st.nfault_low);
  }
  EXPECT_EQ(static_cast<int>(g4::BoardFault::kGateDriverFault), 3);
  EXPECT_EQ(static_cast<int>(g4::BoardFault::kGateDriverNoAnswer), 4);
}

TEST(G474PowerStage, As5047Decode) {
  std::uint32_t c = 0;
  EXPECT_TRUE(g4::As5047Encoder::decode(0x8001u, c));  // two ones: even parity
  EXPECT_EQ(c, 1u);
  EXPECT_FALSE(g4::As5047Encoder::decode(0x0001u, c)) << "odd parity";
  EXPECT_FALSE(g4::As5047Encoder::decode(0xC000u, c)) << "error flag";
}

}  // namespace
