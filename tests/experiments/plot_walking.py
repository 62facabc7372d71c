#!/usr/bin/env python3
"""Plots of experiment walking (seed 003 §5.3): the MPC walk (COM against its LIPM reference,
posture, foot forces), VMC against MPC on the same walk, and both under the lateral push."""
import csv
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def walk(out):
    m = read(out / "mpc.csv")
    v = read(out / "vmc.csv")
    fig, ax = plt.subplots(4, 1, figsize=(9, 11), sharex=True)
    t = m["t_s"]
    ax[0].plot(t, m["x_m"], label="COM x (MPC)")
    ax[0].plot(t, m["x_ref_m"], "--", label="reference x")
    ax[0].set_ylabel("x (m)")
    ax[0].legend()
    ax[1].plot(t, m["y_m"], label="COM y (MPC)")
    ax[1].plot(t, m["y_ref_m"], "--", label="reference y (LIPM)")
    ax[1].plot(v["t_s"], v["y_m"], ":", label="COM y (VMC)")
    ax[1].set_ylabel("y (m)")
    ax[1].legend()
    ax[2].plot(t, m["roll_deg"], label="roll (MPC)")
    ax[2].plot(t, m["pitch_deg"], label="pitch (MPC)")
    ax[2].plot(v["t_s"], v["roll_deg"], ":", label="roll (VMC)")
    ax[2].axhline(3, color="grey", lw=0.5)
    ax[2].axhline(-3, color="grey", lw=0.5)
    ax[2].set_ylabel("angle (deg)")
    ax[2].legend()
    ax[3].plot(t, m["fz_left_N"], label="F_z left (MPC)")
    ax[3].plot(t, m["fz_right_N"], label="F_z right (MPC)")
    ax[3].set_ylabel("force (N)")
    ax[3].set_xlabel("t (s)")
    ax[3].legend()
    fig.tight_layout()
    fig.savefig(out / "walking.png", dpi=120)


def push(out):
    m = read(out / "mpc_push.csv")
    v = read(out / "vmc_push.csv")
    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for d, name in ((m, "MPC"), (v, "VMC")):
        ax[0].plot(d["t_s"], d["roll_deg"], label=f"roll ({name})")
        ax[1].plot(d["t_s"], d["y_m"], label=f"COM y ({name})")
        ax[2].plot(d["t_s"], d["fy_left_N"], label=f"F_y left, given ({name})")
        ax[2].plot(d["t_s"], d["want_fy_left_N"], "--", label=f"F_y left, asked ({name})")
    ax[1].plot(m["t_s"], m["y_ref_m"], "k:", label="reference y")
    ax[0].set_ylabel("roll (deg)")
    ax[1].set_ylabel("y (m)")
    ax[2].set_ylabel("force (N)")
    ax[2].set_xlabel("t (s)")
    for a in ax:
        a.legend(fontsize=8)
    fig.suptitle("Lateral push: VMC against MPC")
    fig.tight_layout()
    fig.savefig(out / "push.png", dpi=120)


def wpg(out):
    w = read(out / "wpg.csv")
    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    t = w["t_s"]
    ax[0].plot(t, w["fz_left_N"], label="F^d_z left")
    ax[0].plot(t, w["fz_right_N"], label="F^d_z right")
    ax[0].set_ylabel("force (N)")
    ax[0].legend()
    ax[1].plot(t, [z - a for z, a in zip(w["zmp_left_x_m"], w["ankle_left_x_m"])], label="Z^d_x - ankle, left")
    ax[1].plot(t, [z - a for z, a in zip(w["zmp_right_x_m"], w["ankle_right_x_m"])], label="Z^d_x - ankle, right")
    ax[1].set_ylabel("ZMP in foot (m)")
    ax[1].legend()
    ax[2].plot(t, w["com_y_m"], label="COM y")
    ax[2].plot(t, w["zmp_y_m"], label="global ZMP y")
    ax[2].set_ylabel("y (m)")
    ax[2].set_xlabel("t (s)")
    ax[2].legend()
    fig.suptitle("Seed 000 WPG: heel-to-toe ZMP and force per foot")
    fig.tight_layout()
    fig.savefig(out / "wpg.png", dpi=120)


def main():
    out = pathlib.Path(sys.argv[1])
    walk(out)
    push(out)
    wpg(out)


if __name__ == "__main__":
    main()
