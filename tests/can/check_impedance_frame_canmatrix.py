#!/usr/bin/python3
"""The impedance JointCommandGroup bytes of tests/can/test_joint_command.cpp (computed by hand),
decoded by an independent DBC reader (Debian python3-canmatrix): each field must come back.

usage: check_impedance_frame_canmatrix.py plantar.dbc
"""
import sys

import canmatrix.formats

HAND_BYTES = {0: 0x9B, 1: 0x45, 2: 0x88, 3: 0x13, 4: 0x64, 5: 0xC0, 6: 0xF9,
              32: 0x2C, 33: 0xC1, 45: 0x40, 46: 0x9F, 47: 0x3E}
EXPECTED = {"mode": 4, "j0_position_rad": 0.5, "j0_velocity_rad_s": 1.0,
            "j0_torque_ff_Nm": -20.0, "j0_kp_Nm_per_rad": 150.0, "j0_kd_Nms_per_rad": 2.4,
            "j5_kp_Nm_per_rad": 2000.0, "j5_kd_Nms_per_rad": 100.0, "j3_kp_Nm_per_rad": 0.0,
            "j5_position_rad": 0.0}


def main():
    frame = canmatrix.formats.loadp_flat(sys.argv[1]).frame_by_name("JointCommandGroup")
    if frame.size != 48:
        print(f"JointCommandGroup: {frame.size} bytes in the DBC, expected 48")
        return 1
    data = bytes(HAND_BYTES.get(i, 0) for i in range(48))
    decoded = frame.decode(data)
    failed = 0
    for name, want in EXPECTED.items():
        got = float(decoded[name].phys_value)
        ok = abs(got - want) < 1e-6
        failed += not ok
        print(f"{name}: {got} (expected {want}){'' if ok else '  MISMATCH'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
