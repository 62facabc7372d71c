#!/usr/bin/env python3
"""Plots of experiment impact: seed 002 Fig. 4 (contact-space velocity with the MPC's bound and
plans, force, penetration, effective mass; baseline dashed) and Fig. 3 (learning data, RLS)."""
import csv
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    out = {}
    for k in rows[0]:
        try:
            out[k] = [float(r[k]) for r in rows]
        except ValueError:
            out[k] = [r[k] for r in rows]
    return out


def plans(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    labels = []
    for r in rows:
        if r["label"] not in labels:
            labels.append(r["label"])
    return {lab: [r for r in rows if r["label"] == lab] for lab in labels}


def figure4(out):
    ours = read(out / "impact_mpc.csv")
    base = read(out / "impact_baseline.csv")
    planned = plans(out / "plans.csv")
    fig, axes = plt.subplots(4, 1, figsize=(8, 11), sharex=True)
    ax = axes[0]
    # The bound is what the approach tracks; after contact the admittance takes over.
    bound = [b if c < 0.5 else float("nan") for b, c in zip(ours["v_bound_mps"], ours["contact"])]
    ax.plot(ours["t_s"], bound, color="navy", lw=1.5, label="max pre-impact velocity (MPC)")
    ax.plot(ours["t_s"], ours["v_mps"], "k", lw=1.5, label="impact-aware")
    ax.plot(base["t_s"], base["v_mps"], "c--", lw=1.2, label="baseline")
    colors = plt.cm.autumn([i / max(1, len(planned) - 1) * 0.6 for i in range(len(planned))])
    for color, (label, rows) in zip(colors, planned.items()):
        ax.plot([float(r["t_s"]) for r in rows], [float(r["zdot_mps"]) for r in rows], ":",
                color=color, lw=1.5, label=f"plan {label}")
    ax.set_ylabel("velocity along n [m/s]")
    ax.legend(fontsize=7, ncol=2)
    ax = axes[1]
    ax.plot(ours["t_s"], ours["force_meas_N"], color="0.7", lw=0.5, label="measured")
    ax.plot(ours["t_s"], ours["force_N"], "k", lw=1.5, label="impact-aware")
    ax.plot(base["t_s"], base["force_N"], "c--", lw=1.2, label="baseline")
    ax.axhline(60.0, color="g", lw=1, label="desired 60 N")
    for color, (label, rows) in zip(colors, planned.items()):
        if label == "contact":
            ax.plot([float(r["t_s"]) for r in rows], [float(r["force_N"]) for r in rows], ":",
                    color=color, lw=1.5, label="plan at contact")
    ax.set_ylabel("contact force [N]")
    ax.legend(fontsize=7)
    ax = axes[2]
    ax.plot(ours["t_s"], [max(0.0, z) for z in ours["z_m"]], "k", lw=1.5, label="impact-aware")
    ax.plot(base["t_s"], [max(0.0, z) for z in base["z_m"]], "c--", lw=1.2, label="baseline")
    ax.set_ylabel("penetration z [m]")
    ax.legend(fontsize=7)
    ax = axes[3]
    ax.plot(ours["t_s"], ours["m_eff_kg"], "k", lw=1.5, label="impact-aware")
    ax.plot(base["t_s"], base["m_eff_kg"], "c--", lw=1.2, label="baseline")
    ax.set_ylabel("effective mass [kg]")
    ax.set_xlabel("time [s]")
    for a in axes:
        a.grid(True, alpha=0.3)
    fig.suptitle("Impact on the soft dice (seed 002 Fig. 4, simulated)")
    fig.tight_layout()
    fig.savefig(out / "impact_fig4.png", dpi=120)

    fig, ax = plt.subplots(figsize=(8, 3))
    for name, d, style in (("impact-aware", ours, "k"), ("baseline", base, "c--")):
        ratio = [max(a, b, c) for a, b, c in zip(d["ratio_qd"], d["ratio_qdd"], d["ratio_tau"])]
        ax.plot(d["t_s"], ratio, style, lw=1, label=name)
    ax.axhline(1.0, color="r", lw=1)
    ax.set_ylabel("max |value| / limit")
    ax.set_xlabel("time [s]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "impact_limits.png", dpi=120)


def figure3(out):
    d = read(out / "learning.csv")
    idx = [i for i, c in enumerate(d["in_contact"]) if c > 0.5]
    fig = plt.figure(figsize=(11, 4))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.scatter([d["z_m"][i] for i in idx][::5], [d["zdot_mps"][i] for i in idx][::5],
               [d["force_meas_N"][i] for i in idx][::5], s=1, c=[d["force_meas_N"][i] for i in idx][::5])
    ax.set_xlabel("z [m]")
    ax.set_ylabel("z_dot [m/s]")
    ax.set_zlabel("f [N]")
    ax.set_title("learning data (seed Fig. 3)")
    ax = fig.add_subplot(1, 2, 2)
    ax.plot(d["t_s"], d["alpha_hat"], label="alpha estimate [N/m]")
    ax.plot(d["t_s"], [40 * b for b in d["beta_hat"]], label="40 x beta estimate [N s/m]")
    ax.set_xlabel("time [s]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("RLS (eq. 19-21)")
    fig.tight_layout()
    fig.savefig(out / "learning.png", dpi=120)


def main():
    out = pathlib.Path(sys.argv[1])
    figure4(out)
    figure3(out)


if __name__ == "__main__":
    main()
