// QEMU instruction counts of the quaternion basics (label bench, run by ./plantar bench).
#include <cstdint>

#include "plantar/common/quaternion.hpp"
#include "plantar/hw/mcu/instruction_counter.hpp"

namespace {

constexpr std::uint32_t kCalls = 10000;

}  // namespace

int main() {
  volatile float sink = 0.0f;
  plantar::Quaternionf a{0.9f, 0.1f, -0.3f, 0.2f};
  const plantar::Quaternionf b = plantar::Quaternionf{0.7f, -0.2f, 0.5f, 0.1f}.normalized();
  plantar::hw::mcu::measure_instructions("quaternion_product_float", kCalls, [&](std::uint32_t) {
    a = a * b;
    sink = a.w;
  });
  Eigen::Vector3f v(0.3f, -1.0f, 2.0f);
  plantar::hw::mcu::measure_instructions("quaternion_rotate_float", kCalls, [&](std::uint32_t) {
    v = b.rotate(v);
    sink = v.x();
  });
  (void)sink;
  return 0;
}
