#!/usr/bin/env python3
"""Plot of ./plantar demo: target and joint angle, torque and q-axis current."""
import csv
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    out = pathlib.Path(sys.argv[1])
    with open(out / "demo.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    col = {k: [float(r[k]) for r in rows] for k in rows[0]}
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    ax1.plot(col["t_s"], col["target_deg"], "k--", lw=1, label="target")
    ax1.plot(col["t_s"], col["q_deg"], label="joint (plant)")
    ax1.set_ylabel("angle [deg]")
    ax1.legend()
    ax1.grid(True, alpha=0.3)
    ax1.set_title("plantar demo: U-K joint control on the simulated M107-class joint")
    ax2.plot(col["t_s"], col["torque_Nm"], label="commanded torque [N m]")
    ax2.plot(col["t_s"], col["iq_A"], label="i_q [A]")
    ax2.set_xlabel("t [s]")
    ax2.legend()
    ax2.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "demo.png", dpi=110)


if __name__ == "__main__":
    main()
