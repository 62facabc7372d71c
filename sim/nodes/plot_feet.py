"""plantar-demo's feet.csv as a plot: each foot's estimated load, tendon tension and heel and
metacarpus forces (SoftFoot estimator in plantard, from the simulated IMU boards' stream), with
the load the simulation applied (feet_truth.json next to the CSV)."""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def applied_load(truth_path: str, foot: str):
    if not os.path.exists(truth_path):
        return [], []
    with open(truth_path) as f:
        truth = json.load(f)
    for board in truth["boards"]:
        if board["foot"] == foot:
            return [p["t_s"] for p in board["loads"]], [p["load_N"] for p in board["loads"]]
    return [], []


def main(csv_path: str, png_path: str) -> None:
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    feet = sorted({r["foot"] for r in rows})
    if not feet:
        print("plot_feet: no samples")
        return
    truth = os.path.join(os.path.dirname(csv_path), "feet_truth.json")
    fig, axes = plt.subplots(len(feet), 1, sharex=True, figsize=(9, 3.2 * len(feet)))
    axes = axes if len(feet) > 1 else [axes]
    t_end = max(float(r["t_s"]) for r in rows)
    for ax, foot in zip(axes, feet):
        mine = [r for r in rows if r["foot"] == foot and r["valid"] == "1"]
        t = [float(r["t_s"]) for r in mine]
        for key, label in [("load_N", "load W (estimated)"), ("tendon_N", "tendon"),
                           ("heel_N", "heel pad"), ("metacarpus_N", "metacarpus pad")]:
            ax.plot(t, [float(r[key]) for r in mine], ".", markersize=2, label=label)
        tt, ww = applied_load(truth, foot)
        if tt:
            tt, ww = tt + [t_end], ww + [ww[-1]]
            ax.plot([x for x in tt if x <= t_end] + [t_end],
                    [w for x, w in zip(tt, ww) if x <= t_end] + [ww[-1]],
                    "k--", label="load W (simulated)")
        ax.set_ylabel(foot + " foot [N]")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    axes[-1].set_xlabel("time since the IMU boards started [s]")
    fig.suptitle("plantar demo: SoftFoot contact forces on DDS")
    fig.tight_layout()
    fig.savefig(png_path, dpi=100)
    print("plot_feet: wrote", png_path)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
