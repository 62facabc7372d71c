#!/usr/bin/env python3
"""Plots of experiment imu-accuracy: inclination RMSE against beta per scenario and filter mode
(modes without a beta, robust and robust_q30, as a horizontal line at their defaults), one IMU's
inclination error over the shake scenario for each mode at the default beta, and, when the real
recordings were present, each mode's RMSE per trial and mean (real_data.png)."""
import csv
import json
import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    out = pathlib.Path(sys.argv[1])
    summary = json.loads((out / "summary.json").read_text())
    with open(out / "rmse.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    scenarios = summary["scenarios"]
    modes = list(summary["modes"])
    fig, axes = plt.subplots(1, len(scenarios), figsize=(4 * len(scenarios), 3.6), sharey=False)
    for ax, scenario in zip(axes, scenarios):
        betas = sorted({float(r["beta"]) for r in rows})
        for mode in modes:
            pts = sorted((float(r["beta"]), float(r["incl_rmse_deg"]))
                         for r in rows if r["mode"] == mode and r["scenario"] == scenario)
            if len(pts) == 1:  # no beta: its defaults, across the beta axis
                ax.plot([betas[0], betas[-1]], [pts[0][1]] * 2, linestyle="--", label=mode)
            else:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=mode)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(scenario)
        ax.set_xlabel("beta")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("inclination RMSE [deg]")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(out / "rmse_vs_beta.png", dpi=110)

    with open(out / "trace.csv", newline="") as f:
        trace = list(csv.DictReader(f))
    t = [float(r["t_s"]) for r in trace]
    fig, ax = plt.subplots(figsize=(10, 3.6))
    for mode in modes:
        ax.plot(t, [float(r[mode]) if r[mode] != "nan" else math.nan for r in trace],
                label=mode, linewidth=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("inclination error [deg]")
    ax.set_title(f"IMU 4, shake scenario, beta = {summary['default_beta']}")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "shake_trace.png", dpi=110)
    plot_real_data(out, summary.get("real_data", {}))


def plot_real_data(out, real):
    """Grouped bars: inclination RMSE per trial and mean, every mode at its defaults."""
    if not real.get("present") or "modes" not in real:
        return
    modes = list(real["modes"])
    trials = list(real["modes"][modes[0]]["by_trial"])
    groups = trials + ["mean"]
    width = 0.8 / len(modes)
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for i, mode in enumerate(modes):
        m = real["modes"][mode]
        values = [m["by_trial"][t]["incl_rmse_deg"] for t in trials] + [m["mean_incl_rmse_deg"]]
        ax.bar([g + i * width for g in range(len(groups))], values, width, label=mode)
    ax.set_xticks([g + 0.4 - width / 2 for g in range(len(groups))])
    ax.set_xticklabels(groups)
    ax.set_ylabel("inclination RMSE [deg]")
    ax.set_title("Real recordings (TUM VI, optical reference), defaults")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "real_data.png", dpi=110)


if __name__ == "__main__":
    main()
