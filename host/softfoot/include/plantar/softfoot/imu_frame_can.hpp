// The estimator's input from the IMU board's CAN messages (can_defs/plantar.dbc): ImuQuatA carries
// IMUs 0..4, ImuQuatB 5..9, ImuQuatC 10..12, each a Q15 quaternion (w, x, y, z) and a status.
// imu i of the messages is imu i of the model (config/softfoot.toml [imus]). An IMU is usable when
// its status is ok; the estimator checks the quaternion itself.
#pragma once

#include "plantar/can/messages.hpp"
#include "plantar/common/softfoot_model.hpp"

namespace plantar::softfoot {

struct ImuQuatMessages {
  can::ImuQuatA a{};
  can::ImuQuatB b{};
  can::ImuQuatC c{};
};

// Decoded messages -> frame (valid = status ok), stamped with the host time of the set.
ImuFrame imu_frame_from_can(const ImuQuatMessages& messages, double time_s);

// Frame -> messages (what an IMU board sends): components clamped to the Q15 range, w >= 0,
// status ok for valid IMUs and not_initialised otherwise. Alive counters are left at 0.
ImuQuatMessages imu_messages_from_frame(const ImuFrame& frame);

}  // namespace plantar::softfoot
