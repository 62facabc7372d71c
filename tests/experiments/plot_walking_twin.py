"""Trunk angles and forward travel of the walking-twin experiment's four cases (trace.csv)."""
import csv
import sys
from collections import defaultdict

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

out = sys.argv[1]
rows = defaultdict(list)
with open(f"{out}/trace.csv") as f:
    for r in csv.DictReader(f):
        rows[r["case"]].append({k: (float(v) if k != "case" else v) for k, v in r.items()})
fig, ax = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
for name, rs in rows.items():
    t = [r["t_s"] for r in rs]
    ax[0].plot(t, [r["roll_deg"] for r in rs], label=name)
    ax[1].plot(t, [r["pitch_deg"] for r in rs], label=name)
    ax[2].plot(t, [r["x_m"] for r in rs], label=name)
for a, lab in zip(ax, ["trunk roll [deg]", "trunk pitch [deg]", "trunk x [m]"]):
    a.set_ylabel(lab)
    a.grid(True)
for a in ax[:2]:
    a.axhline(3, color="k", ls=":")
    a.axhline(-3, color="k", ls=":")
ax[0].legend()
ax[2].set_xlabel("t [s] (twin time; 1 s standing calibration first)")
fig.suptitle("Walking stack on the MuJoCo twin: MPC vs VMC, on the estimate and on the truth")
fig.tight_layout()
fig.savefig(f"{out}/walking_twin.png", dpi=100)
