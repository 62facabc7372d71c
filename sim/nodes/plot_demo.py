"""plantar-demo's joints.csv as a plot: each joint's target and position over the scenario."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(csv_path: str, png_path: str) -> None:
    with open(csv_path, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1:]
    if not data:
        print("plot_demo: no samples")
        return
    t = [float(r[0]) for r in data]
    joints = [h[: -len("_target_rad")] for h in header if h.endswith("_target_rad")]
    fig, axes = plt.subplots(len(joints), 1, sharex=True, figsize=(9, 2.0 * len(joints)))
    axes = axes if len(joints) > 1 else [axes]
    for ax, joint in zip(axes, joints):
        k = header.index(joint + "_target_rad")
        ax.plot(t, [float(r[k]) for r in data], "--", label="target (DDS)")
        ax.plot(t, [float(r[k + 1]) for r in data], label="position (CAN feedback)")
        ax.set_ylabel(joint + " [rad]", fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("plantar demo: simulated robot through plantard")
    fig.tight_layout()
    fig.savefig(png_path, dpi=100)
    print("plot_demo: wrote", png_path)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
