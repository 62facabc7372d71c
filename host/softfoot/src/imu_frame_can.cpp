#include "plantar/softfoot/imu_frame_can.hpp"

#include <algorithm>
#include <array>

namespace plantar::softfoot {
namespace {

// Where IMU k's signals live in a message type.
template <typename M>
struct Slot {
  float M::*w;
  float M::*x;
  float M::*y;
  float M::*z;
  can::ImuStatus M::*status;
};

using can::ImuQuatA;
using can::ImuQuatB;
using can::ImuQuatC;

constexpr std::array<Slot<ImuQuatA>, 5> kSlotsA{{
    {&ImuQuatA::imu0_qw, &ImuQuatA::imu0_qx, &ImuQuatA::imu0_qy, &ImuQuatA::imu0_qz,
     &ImuQuatA::imu0_status},
    {&ImuQuatA::imu1_qw, &ImuQuatA::imu1_qx, &ImuQuatA::imu1_qy, &ImuQuatA::imu1_qz,
     &ImuQuatA::imu1_status},
    {&ImuQuatA::imu2_qw, &ImuQuatA::imu2_qx, &ImuQuatA::imu2_qy, &ImuQuatA::imu2_qz,
     &ImuQuatA::imu2_status},
    {&ImuQuatA::imu3_qw, &ImuQuatA::imu3_qx, &ImuQuatA::imu3_qy, &ImuQuatA::imu3_qz,
     &ImuQuatA::imu3_status},
    {&ImuQuatA::imu4_qw, &ImuQuatA::imu4_qx, &ImuQuatA::imu4_qy, &ImuQuatA::imu4_qz,
     &ImuQuatA::imu4_status},
}};
constexpr std::array<Slot<ImuQuatB>, 5> kSlotsB{{
    {&ImuQuatB::imu5_qw, &ImuQuatB::imu5_qx, &ImuQuatB::imu5_qy, &ImuQuatB::imu5_qz,
     &ImuQuatB::imu5_status},
    {&ImuQuatB::imu6_qw, &ImuQuatB::imu6_qx, &ImuQuatB::imu6_qy, &ImuQuatB::imu6_qz,
     &ImuQuatB::imu6_status},
    {&ImuQuatB::imu7_qw, &ImuQuatB::imu7_qx, &ImuQuatB::imu7_qy, &ImuQuatB::imu7_qz,
     &ImuQuatB::imu7_status},
    {&ImuQuatB::imu8_qw, &ImuQuatB::imu8_qx, &ImuQuatB::imu8_qy, &ImuQuatB::imu8_qz,
     &ImuQuatB::imu8_status},
    {&ImuQuatB::imu9_qw, &ImuQuatB::imu9_qx, &ImuQuatB::imu9_qy, &ImuQuatB::imu9_qz,
     &ImuQuatB::imu9_status},
}};
constexpr std::array<Slot<ImuQuatC>, 3> kSlotsC{{
    {&ImuQuatC::imu10_qw, &ImuQuatC::imu10_qx, &ImuQuatC::imu10_qy, &ImuQuatC::imu10_qz,
     &ImuQuatC::imu10_status},
    {&ImuQuatC::imu11_qw, &ImuQuatC::imu11_qx, &ImuQuatC::imu11_qy, &ImuQuatC::imu11_qz,
     &ImuQuatC::imu11_status},
    {&ImuQuatC::imu12_qw, &ImuQuatC::imu12_qx, &ImuQuatC::imu12_qy, &ImuQuatC::imu12_qz,
     &ImuQuatC::imu12_status},
}};
static_assert(kSlotsA.size() + kSlotsB.size() + kSlotsC.size() == kImuCount);

template <typename M, std::size_t N>
void read(const M& m, const std::array<Slot<M>, N>& slots, int first, ImuFrame& f) {
  for (std::size_t k = 0; k < N; ++k) {
    const Slot<M>& s = slots[k];
    f.orientation[first + k] = {m.*s.w, m.*s.x, m.*s.y, m.*s.z};
    f.valid[first + k] = m.*s.status == can::ImuStatus::kOk;
  }
}

// The largest Q15 value: the signals' range ends one LSB below 1.
constexpr float kQ15Max = 32767.0F / 32768.0F;

float q15_clamp(double v) {
  return std::clamp(static_cast<float>(v), -1.0F, kQ15Max);
}

template <typename M, std::size_t N>
void write(const ImuFrame& f, const std::array<Slot<M>, N>& slots, int first, M& m) {
  for (std::size_t k = 0; k < N; ++k) {
    const Slot<M>& s = slots[k];
    const Quaterniond& q = f.orientation[first + k];
    const double sign = q.w < 0 ? -1.0 : 1.0;
    m.*s.w = q15_clamp(sign * q.w);
    m.*s.x = q15_clamp(sign * q.x);
    m.*s.y = q15_clamp(sign * q.y);
    m.*s.z = q15_clamp(sign * q.z);
    m.*s.status = f.valid[first + k] ? can::ImuStatus::kOk : can::ImuStatus::kNotInitialised;
  }
}

}  // namespace

ImuFrame imu_frame_from_can(const ImuQuatMessages& messages, double time_s) {
  ImuFrame f;
  f.time_s = time_s;
  read(messages.a, kSlotsA, 0, f);
  read(messages.b, kSlotsB, 5, f);
  read(messages.c, kSlotsC, 10, f);
  return f;
}

ImuQuatMessages imu_messages_from_frame(const ImuFrame& frame) {
  ImuQuatMessages m;
  write(frame, kSlotsA, 0, m.a);
  write(frame, kSlotsB, 5, m.b);
  write(frame, kSlotsC, 10, m.c);
  return m;
}

}  // namespace plantar::softfoot
