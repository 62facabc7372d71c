#!/usr/bin/env python3
"""Plots of experiment twin: one PNG per check, its figure and bar in the title
(out/twin/summary.json)."""
import csv
import json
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


def title(entry, label):
    verdict = "pass" if entry["pass"] else "FAIL"
    return f"{label}: {entry['value']:.3g} (bar {entry['bar']:.3g} {entry['unit']}) {verdict}"


def save(fig, out, entry):
    fig.tight_layout()
    fig.savefig(out / entry["figure"], dpi=110)
    plt.close(fig)


def lines(out, entry, csv_name, columns, ylabel, label):
    """One time-series figure: the columns of csv_name against t_s."""
    data = read(out / csv_name)
    fig, ax = plt.subplots(figsize=(7, 4))
    for col, legend in columns:
        ax.plot(data["t_s"], data[col], label=legend)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    ax.set_title(title(entry, label), fontsize=9)
    save(fig, out, entry)


def main():
    out = pathlib.Path(sys.argv[1])
    s = json.loads((out / "summary.json").read_text())

    lines(out, s["energy_conservation"], "energy.csv", [("energy_J", "E(t) - E(0)")],
          "E(t) - E(0) [J]", "energy drift / KE0")
    lines(out, s["free_fall"], "free_fall.csv",
          [("com_z_m", "twin COM z"), ("closed_form_z_m", "c0 + v0 t - g t^2/2")],
          "COM height [m]", "free-fall COM error")
    lines(out, s["pendulum"], "pendulum.csv", [("angle_rad", "left hip pitch")],
          "left hip pitch [rad]", "pendulum period error")
    lines(out, s["push_momentum"], "push.csv",
          [("px_Ns", "p_x"), ("py_Ns", "p_y"), ("pz_Ns", "p_z"), ("impulse_y_Ns", "F_y min(t, T)")],
          "momentum change [N s]", "momentum vs impulse")
    lines(out, s["contact_force_sum"], "contact_sum.csv",
          [("force_sum_z_N", "sum of feet F_z"), ("weight_N", "m g")], "force [N]",
          "contact force sum at rest")

    t = read(out / "standing_torques.csv")
    fig, ax = plt.subplots(figsize=(8, 4))
    x = range(len(t["joint"]))
    ax.bar([i - 0.2 for i in x], t["twin_Nm"], 0.4, label="twin (applied)")
    ax.bar([i + 0.2 for i in x], t["host_Nm"], 0.4, label="host -J^T w")
    ax.set_xticks(list(x))
    ax.set_xticklabels(t["joint"], rotation=30, fontsize=8)
    ax.set_ylabel("joint torque [N m]")
    ax.legend()
    ax.set_title(title(s["standing_torques"], "standing |tau_twin - tau_host|"), fontsize=9)
    save(fig, out, s["standing_torques"])

    k = read(out / "coupling.csv")
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for col, lab in (("knee_fine_rad", "PMSM, MuJoCo 50 us"), ("knee_0p5ms_rad", "PMSM, 0.5 ms"),
                     ("knee_1ms_rad", "PMSM, 1 ms"), ("knee_ideal_rad", "ideal current, 0.5 ms")):
        ax[0].plot(k["t_s"], k[col], label=lab)
    ax[0].set_ylabel("left knee [rad]")
    ax[0].legend(fontsize=8)
    ax[1].plot(k["t_s"], [a - b for a, b in zip(k["knee_0p5ms_rad"], k["knee_fine_rad"])],
               label="0.5 ms - 50 us")
    ax[1].plot(k["t_s"], [a - b for a, b in zip(k["knee_1ms_rad"], k["knee_fine_rad"])],
               label="1 ms - 50 us")
    ax[1].plot(k["t_s"], [a - b for a, b in zip(k["knee_ideal_rad"], k["knee_0p5ms_rad"])],
               label="ideal - PMSM (0.5 ms)")
    ax[1].set_xlabel("time [s]")
    ax[1].set_ylabel("knee difference [rad]")
    ax[1].legend(fontsize=8)
    ax[0].set_title(title(s["coupling"], "coupling error (squat)"), fontsize=9)
    save(fig, out, s["coupling"])


if __name__ == "__main__":
    main()
