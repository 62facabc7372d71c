// QEMU instruction counts of the firmware control math (label bench, run by ./plantar bench):
// Madgwick 6-axis / 9-axis update and one FOC current-loop chain, float, as on the MCUs.
#include <cstdint>

#include "plantar/common/joint_control.hpp"
#include "plantar/common/madgwick.hpp"
#include "plantar/common/motor_math.hpp"
#include "plantar/hw/mcu/instruction_counter.hpp"

namespace {

constexpr std::uint32_t kCalls = 4000;

// Varied inputs (cycled) so no call is constant-folded.
float varied(std::uint32_t i, float scale) {
  return scale * static_cast<float>(i & 15u) / 16.0f;
}

}  // namespace

int main() {
  volatile float sink = 0.0f;
  plantar::Madgwickf six(plantar::MadgwickSettings<float>{0.1f, 1000.0f});
  plantar::hw::mcu::measure_instructions("madgwick_6axis_float", kCalls, [&](std::uint32_t i) {
    six.update_imu({0.1f + varied(i, 1.0f), -0.2f, 0.05f}, {varied(i, 0.3f), -0.1f, 9.81f});
    sink = six.quaternion().w;
  });
  plantar::Madgwickf nine(plantar::MadgwickSettings<float>{0.1f, 1000.0f});
  plantar::hw::mcu::measure_instructions("madgwick_9axis_float", kCalls, [&](std::uint32_t i) {
    nine.update_marg({0.1f + varied(i, 1.0f), -0.2f, 0.05f}, {varied(i, 0.3f), -0.1f, 9.81f},
                     {20.0f, varied(i, 3.0f), -40.0f});
    sink = nine.quaternion().w;
  });

  // Clarke (two sensors) + Park + 2 PI + inverse Park + SVPWM.
  plantar::PiController<float> pi_d(
      plantar::PiSettings<float>{0.8f, 380.0f, 480.0f, -27.0f, 27.0f});
  plantar::PiController<float> pi_q(
      plantar::PiSettings<float>{0.8f, 380.0f, 480.0f, -27.0f, 27.0f});
  const auto foc = [&](std::uint32_t i, const plantar::SinCos<float>& sc) {
    const plantar::Dq<float> cur =
        plantar::park(plantar::clarke_two_phase(3.0f + varied(i, 1.0f), -1.0f), sc);
    const plantar::Dq<float> v{pi_d.update(0.0f - cur.d, 5e-5f).output,
                               pi_q.update(10.0f - cur.q, 5e-5f).output};
    sink = plantar::svpwm(plantar::inverse_park(v, sc), 48.0f).duty_a;
  };
  const plantar::SinCos<float> fixed = plantar::SinCos<float>::of(0.7f);
  plantar::hw::mcu::measure_instructions("foc_chain_float_precomputed_sincos", kCalls,
                                         [&](std::uint32_t i) { foc(i, fixed); });
  plantar::hw::mcu::measure_instructions(
      "foc_chain_float_with_sincosf", kCalls,
      [&](std::uint32_t i) { foc(i, plantar::SinCos<float>::of(varied(i, 6.0f) - 3.0f)); });

  const plantar::UkJointController<float> law(5.0f, plantar::UkGains<float>{20.0f, 0.5f, -0.23f});
  plantar::UkJointInput<float> in;
  in.inertia_nominal_kgm2 = 0.79f;
  plantar::hw::mcu::measure_instructions("uk_joint_float", kCalls, [&](std::uint32_t i) {
    in.position_rad = varied(i, 0.1f);
    in.rho_rad_s2 = 8.0f + varied(i, 1.0f);
    sink = law.update(in).tau_Nm;
  });
  (void)sink;
  return 0;
}
