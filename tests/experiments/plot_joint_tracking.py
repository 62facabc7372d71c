#!/usr/bin/env python3
"""Plots of experiment joint-tracking: step and sine responses per case (U-K, old PID, fair PID),
and the current step."""
import csv
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


CONTROLLERS = (("uk_deg", "U-K"), ("pid_old_deg", "old PID"), ("pid_fair_deg", "fair PID"),
               ("pid_same_poles_deg", "PID, U-K's poles"))


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:  # a case where every controller faulted at once
        return {k: [] for k in ("t_s", "ref_deg") + tuple(c for c, _ in CONTROLLERS)}
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def main():
    out = pathlib.Path(sys.argv[1])
    cases = sorted(p.stem[len("step_"):] for p in out.glob("step_*.csv"))
    fig, axes = plt.subplots(len(cases), 2, figsize=(12, 2.6 * len(cases)), squeeze=False)
    for row, case in enumerate(cases):
        for col, kind in enumerate(("step", "sine")):
            d = read(out / f"{kind}_{case}.csv")
            ax = axes[row][col]
            if kind == "step":
                ax.plot(d["t_s"], d["ref_deg"], "k--", lw=1, label="target")
                for key, label in CONTROLLERS:
                    ax.plot(d["t_s"], d[key], label=label)
                ax.set_ylabel(f"{case}\nangle [deg]")
            else:
                for key, label in CONTROLLERS:
                    err = [a - b for a, b in zip(d[key], d["ref_deg"])]
                    ax.plot(d["t_s"], err, label=label + " error")
                ax.set_ylabel("sine error [deg]")
            ax.grid(True, alpha=0.3)
            if row == 0:
                ax.set_title("30 deg step" if kind == "step" else "20 deg, 0.5 Hz sine: tracking error")
                ax.legend(loc="best", fontsize=8)
            if row == len(cases) - 1:
                ax.set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(out / "joint_tracking.png", dpi=110)

    d = read(out / "current_step.csv")
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot([t * 1e3 for t in d["t_s"]], d["iq_ref_A"], "k--", lw=1, label="i_q reference")
    ax.plot([t * 1e3 for t in d["t_s"]], d["iq_A"], label="i_q (plant)")
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("current [A]")
    ax.set_title("q-axis current step, rotor locked")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "current_step.png", dpi=110)


if __name__ == "__main__":
    main()
