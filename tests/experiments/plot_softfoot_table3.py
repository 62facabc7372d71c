#!/usr/bin/env python3
"""Plots of experiment softfoot-table3: confusion matrix (Table III), relative errors per height
and position (Fig. 7), reconstructed postures with true and estimated forces (Fig. 6)."""
import json
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402


def confusion(out, summary):
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.4))
    for ax, key, title in ((axes[0], "confusion_pct", "this model"),
                           (axes[1], "paper_confusion_pct", "seed 001, Table III")):
        m = summary[key]
        ax.imshow(m, cmap="Blues", vmin=0, vmax=100)
        for a in range(6):
            for e in range(6):
                ax.text(e, a, f"{m[a][e]:.0f}", ha="center", va="center",
                        color="white" if m[a][e] > 50 else "black", fontsize=9)
        ax.set_xticks(range(6), [f"{i + 1}" for i in range(6)])
        ax.set_yticks(range(6), [f"{i + 1}" for i in range(6)])
        ax.set_xlabel("estimated position")
        ax.set_ylabel("actual position")
        ax.set_title(f"{title} (%)")
    fig.tight_layout()
    fig.savefig(out / "confusion.png", dpi=120)


def errors(out, summary):
    heights = summary["heights_mm"]
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.6), sharey=True)
    for ax, key, title in zip(axes, ("e_p_pct", "e_m_pct", "e_h_pct", "e_T_pct"),
                              ("phalanx under the obstacle", "metacarpus", "heel",
                               "total (e_T)")):
        for h, row in zip(heights, summary[key]):
            ax.plot(range(1, 7), row, "o-", label=f"h = {h:.0f} mm")
        ax.axhline(0, color="k", lw=0.8)
        ax.set_title(title)
        ax.set_xlabel("obstacle position p")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("relative error (%)")
    axes[0].legend(fontsize=8)
    fig.suptitle("Fig. 7: relative force errors (eq. 13-14), mean of 2 trials per cell")
    fig.tight_layout()
    fig.savefig(out / "errors.png", dpi=120)


def draw_foot(ax, foot, style, color):
    for line in [foot[p] for p in ("arch", "heel", "metacarpus", "fascia", "toe")] + \
            foot["phalanges"]:
        xs, ys = zip(*line)
        ax.plot(xs, ys, style, color=color, lw=1.6 if style == "-" else 1.0)
    for pad in foot["pads"]:
        ax.add_patch(Circle((pad["x_mm"], pad["y_mm"]), pad["r_mm"], fill=False, color=color,
                            lw=0.8, ls=style))


def postures(out, cases):
    fig, axes = plt.subplots(len(cases), 1, figsize=(10, 3.2 * len(cases)), squeeze=False)
    scale = 4.0  # mm of arrow per newton
    for ax, case in zip(axes[:, 0], cases):
        for post in case["posts"]:
            ax.add_patch(Rectangle((post["x_mm"] - post["half_width_mm"], -25),
                                   2 * post["half_width_mm"], post["top_mm"] + 25,
                                   color="0.8"))
        draw_foot(ax, case["true"], ":", "0.4")
        draw_foot(ax, case["estimated"], "-", "tab:orange")
        for pad, f_true, f_est in zip(case["true"]["pads"], case["true_N"], case["estimated_N"]):
            x, y = pad["x_mm"], pad["y_mm"] - pad["r_mm"]
            if abs(f_true) > 0.05:
                ax.annotate("", (x - 1.5, y), (x - 1.5, y - scale * f_true),
                            arrowprops=dict(arrowstyle="->", color="green", lw=1.5))
            if abs(f_est) > 0.05:
                ax.annotate("", (x + 1.5, y), (x + 1.5, y - scale * f_est),
                            arrowprops=dict(arrowstyle="->", color="red", lw=1.5))
        ax.set_title(f"position {case['position']}, height {case['height_mm']:.0f} mm: "
                     "estimated posture (orange), simulated (grey dotted), "
                     "true forces (green), estimated (red)", fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlim(-10, 275)
        ax.set_ylim(-25, 110)
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
    fig.tight_layout()
    fig.savefig(out / "postures.png", dpi=120)


def main():
    out = pathlib.Path(sys.argv[1])
    summary = json.loads((out / "summary.json").read_text())
    confusion(out, summary)
    errors(out, summary)
    postures(out, json.loads((out / "postures.json").read_text()))


if __name__ == "__main__":
    main()
