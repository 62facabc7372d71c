#!/usr/bin/env python3
"""Plot of experiment faults: one panel per injected fault, with injection, detection and safe state."""
import csv
import json
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# fault name -> (CSV column, axis label)
SIGNALS = {
    "phase_short": ("ia_meas_A", "phase a, measured [A]"),
    "encoder_disconnect": ("iq_A", "i_q (plant) [A]"),
    "bus_overvoltage": ("bus_V", "bus voltage [V]"),
    "blocked_rotor": ("iq_A", "i_q (plant) [A]"),
    "can_silence": ("qdot_rad_s", "output velocity [rad/s]"),
}


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def main():
    out = pathlib.Path(sys.argv[1])
    summary = json.loads((out / "summary.json").read_text())["faults"]
    names = [n for n in SIGNALS if n in summary and (out / f"{n}.csv").exists()]
    fig, axes = plt.subplots(len(names), 1, figsize=(9, 2.4 * len(names)), squeeze=False)
    for ax, name in zip((a[0] for a in axes), names):
        d = read(out / f"{name}.csv")
        s = summary[name]
        col, label = SIGNALS[name]
        ax.plot(d["t_ms"], d[col], lw=1, label=label)
        ax2 = ax.twinx()
        ax2.step(d["t_ms"], d["bridge_cmd"], "k", lw=0.8, alpha=0.4, where="post")
        ax2.set_ylim(-0.1, 1.6)
        ax2.set_yticks([0, 1])
        ax2.set_ylabel("bridge cmd")
        ax.axvline(0, color="tab:orange", ls="--", lw=1, label="injection")
        if s["detected"]:
            t_det = s["inject_to_detect_us"] * 1e-3
            ax.axvline(t_det, color="tab:red", ls="--", lw=1, label="detected")
            ax.axvline(t_det + s["detect_to_safe_us"] * 1e-3, color="tab:green", ls=":", lw=1.5,
                       label=s["safe_state"].replace("_", " "))
            ax.set_title(f"{name}: {s['fault_name']} detected {s['inject_to_detect_us']:.0f} us after "
                         f"injection, safe {s['detect_to_safe_us']:.0f} us later", fontsize=9)
        else:
            ax.set_title(f"{name}: NOT detected", fontsize=9)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize=7)
    axes[-1][0].set_xlabel("t - injection [ms]")
    fig.tight_layout()
    fig.savefig(out / "faults.png", dpi=110)


if __name__ == "__main__":
    main()
