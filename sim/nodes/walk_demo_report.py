"""The walk demo's figures and plots (./plantar demo): reads OUT/truth.csv (the twin's state
every 10 ms, plantar-sim-twin), OUT/locomotion.csv (plantard's walking stack: estimate and
references), OUT/plantard.json (the daemon's summary), writes OUT/summary.json and
trunk.png, com_zmp.png, feet.png, joints.png, walk_strip.png (a side-view stick figure).

    walk_demo_report.py OUT LEG_L2_M LEG_L3_M

Exit 1 when the robot fell or a file is missing; the issue's bars are in summary.json."""
import csv
import json
import math
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

out, l2, l3 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])


def read(name):
    with open(f"{out}/{name}") as f:
        rows = list(csv.DictReader(f))
    return [{k: (v if k == "phase" else float(v)) for k, v in r.items()} for r in rows]


truth = read("truth.csv")
loco = read("locomotion.csv")
daemon = json.load(open(f"{out}/plantard.json"))
deg = 180 / math.pi
walk = [r for r in loco if r["phase"] in ("walk", "done")]
t_walk0 = walk[0]["t_s"] if walk else 0
t_end = truth[-1]["t_s"]
fallen_at = next((r["t_s"] for r in truth if r["z_m"] < 0.6), None)
in_walk = [r for r in truth if r["t_s"] >= t_walk0]

# steps: a foot unloaded (< 20 N) for at least 0.15 s (a swing, not a bounce), then loaded
# again (> 100 N)
steps = 0
for side in ("left", "right"):
    lifted_at = None
    for r in in_walk:
        fz = r[f"fz_{side}_N"]
        if lifted_at is None and fz < 20:
            lifted_at = r["t_s"]
        elif lifted_at is not None and fz > 100:
            steps += r["t_s"] - lifted_at >= 0.15
            lifted_at = None
roll_max = max((abs(r["roll_rad"]) * deg for r in in_walk), default=0)
pitch_max = max((abs(r["pitch_rad"]) * deg for r in in_walk), default=0)
moving = [r for r in in_walk if abs(r["vx_mps"]) > 0.05]
speed = ((moving[-1]["x_m"] - moving[0]["x_m"]) / (moving[-1]["t_s"] - moving[0]["t_s"])
         if len(moving) > 1 and moving[-1]["t_s"] > moving[0]["t_s"] else 0)

# push: impulse from the applied force, recovery: lateral velocity back under 0.05 m/s
push_rows = [r for r in truth if abs(r["push_y_N"]) > 0 or abs(r["push_x_N"]) > 0]
push = None
if push_rows:
    t0 = push_rows[0]["t_s"]
    impulse = sum(math.hypot(r["push_x_N"], r["push_y_N"]) * 0.01 for r in push_rows)
    after = [r for r in truth if r["t_s"] > push_rows[-1]["t_s"] + 0.2]
    recovered = fallen_at is None
    back = next((r["t_s"] for r in after if abs(r["roll_rad"]) * deg < 3 and abs(r["vy_mps"]) < 0.15), None)
    push = {"time_s": t0, "force_N": math.hypot(push_rows[0]["push_x_N"], push_rows[0]["push_y_N"]),
            "impulse_Ns": impulse, "recovered": recovered,
            "recovery_time_s": (back - t0) if (back is not None and recovered) else None}

# estimator errors, the estimate's world placed on the truth's at the start of the log
by_t = {round(r["t_s"], 3): r for r in truth}
pairs = [(e, by_t.get(round(e["t_s"], 3))) for e in loco]
pairs = [(e, t) for e, t in pairs if t is not None]
est = None
if pairs:
    e0, t0r = pairs[0]
    ox, oy, oz = t0r["x_m"] - e0["x_est_m"], t0r["y_m"] - e0["y_est_m"], t0r["z_m"] - e0["z_est_m"]
    wp = [(e, t) for e, t in pairs if e["phase"] in ("walk", "done")]
    n = max(len(wp), 1)
    v = math.sqrt(sum((e["vx_est_mps"] - t["vx_mps"]) ** 2 + (e["vy_est_mps"] - t["vy_mps"]) ** 2 +
                      (e["vz_est_mps"] - t["vz_mps"]) ** 2 for e, t in wp) / n)
    h = math.sqrt(sum((e["z_est_m"] + oz - t["z_m"]) ** 2 for e, t in wp) / n)
    o = math.sqrt(sum((e["roll_est_rad"] - t["roll_rad"]) ** 2 + (e["pitch_est_rad"] - t["pitch_rad"]) ** 2
                      for e, t in wp) / n) * deg
    el, tl = pairs[-1]
    drift = math.hypot(el["x_est_m"] + ox - tl["x_m"], el["y_est_m"] + oy - tl["y_m"])
    dist = math.hypot(tl["x_m"] - t0r["x_m"], tl["y_m"] - t0r["y_m"])
    est = {"velocity_rmse_mps": v, "height_error_rms_m": h, "orientation_error_rms_deg": o,
           "position_drift_m": drift, "distance_m": dist,
           "drift_per_10m_m": drift * 10 / dist if dist > 0.1 else None}
    # ZMP tracking: the feet's combined centre of pressure against the plan's ZMP
    zs = []
    for e, t in wp:
        fz = t["fz_left_N"] + t["fz_right_N"]
        if fz < 50:
            continue
        zx = (t["fz_left_N"] * t["cop_left_x_m"] + t["fz_right_N"] * t["cop_right_x_m"]) / fz
        zy = (t["fz_left_N"] * t["cop_left_y_m"] + t["fz_right_N"] * t["cop_right_y_m"]) / fz
        zs.append((zx - (e["zmp_ref_x_m"] + ox)) ** 2 + (zy - (e["zmp_ref_y_m"] + oy)) ** 2)
    zmp_rmse = math.sqrt(sum(zs) / len(zs)) if zs else None
else:
    zmp_rmse = None

bars = {"steps_min": 20, "trunk_tilt_max_deg": 3.0, "velocity_rmse_max_mps": 0.05,
        "deadline_misses": 0, "frames_lost": 0}
held = {
    "steps": steps >= 20,
    "trunk_tilt": roll_max <= 3 and pitch_max <= 3,
    "velocity_rmse": est is not None and est["velocity_rmse_mps"] <= 0.05,
    "deadline_misses": daemon["locomotion_deadline_misses"] == 0,
    "frames_lost": daemon["frames_lost"] == 0,
    "no_fall": fallen_at is None,
}
summary = {
    "mode": "lock-step: plantard --lockstep and plantar-sim-twin (8 motor-driver firmwares on PMSM "
            "plants, MuJoCo mechanics, trunk IMU) on vcan in User-Mode Linux",
    "sim_time_s": t_end, "steps": steps, "speed_mps": speed,
    "trunk_roll_max_deg": roll_max, "trunk_pitch_max_deg": pitch_max,
    "fallen_at_s": fallen_at, "push": push,
    "zmp_tracking_rmse_m": {"without_sole_correction": zmp_rmse, "with_sole_correction": None,
                            "note": "the sole estimator's ankle correction is not in the loop yet"},
    "touchdown_velocity": None,
    "touchdown_velocity_note": "the impact MPC's bound is not in the walking stack yet",
    "estimator": est,
    "frames_lost": daemon["frames_lost"], "frames_rx": daemon["frames_rx"],
    "deadline_misses": daemon["locomotion_deadline_misses"],
    "locomotion_step_us_max": daemon["locomotion_step_us_max"],
    "locomotion_phase_end": daemon["locomotion_phase"], "locomotion_safe_reason": daemon["locomotion_safe_reason"],
    "nodes_operational": daemon["nodes_operational"],
    "bars": bars, "bar_held": held,
}
json.dump(summary, open(f"{out}/summary.json", "w"), indent=2)

t = [r["t_s"] for r in truth]
fig, ax = plt.subplots(2, 1, figsize=(11, 6), sharex=True)
ax[0].plot(t, [r["roll_rad"] * deg for r in truth], label="twin")
ax[0].plot([e["t_s"] for e in loco], [e["roll_est_rad"] * deg for e in loco], "--", label="plantard's estimate")
ax[1].plot(t, [r["pitch_rad"] * deg for r in truth], label="twin")
ax[1].plot([e["t_s"] for e in loco], [e["pitch_est_rad"] * deg for e in loco], "--", label="plantard's estimate")
for a, lab in zip(ax, ("trunk roll [deg]", "trunk pitch [deg]")):
    a.axhline(3, color="k", ls=":"); a.axhline(-3, color="k", ls=":"); a.set_ylabel(lab); a.grid(True)
    if push:
        a.axvspan(push["time_s"], push["time_s"] + 0.1, color="r", alpha=0.2)
ax[0].legend(); ax[1].set_xlabel("simulated time [s]")
fig.tight_layout(); fig.savefig(f"{out}/trunk.png", dpi=90)

fig, ax = plt.subplots(2, 1, figsize=(11, 6), sharex=True)
if pairs:
    ax[0].plot(t, [r["com_x_m"] for r in truth], label="COM (twin)")
    ax[0].plot([e["t_s"] for e in loco], [e["com_ref_x_m"] + ox for e in loco], "--", label="COM plan")
    ax[0].plot([e["t_s"] for e in loco], [e["zmp_ref_x_m"] + ox for e in loco], ":", label="ZMP plan")
    ax[1].plot(t, [r["com_y_m"] for r in truth], label="COM (twin)")
    ax[1].plot([e["t_s"] for e in loco], [e["com_ref_y_m"] + oy for e in loco], "--", label="COM plan")
    ax[1].plot([e["t_s"] for e in loco], [e["zmp_ref_y_m"] + oy for e in loco], ":", label="ZMP plan")
ax[0].set_ylabel("x [m]"); ax[1].set_ylabel("y [m]"); ax[0].legend(); ax[1].set_xlabel("simulated time [s]")
for a in ax: a.grid(True)
fig.tight_layout(); fig.savefig(f"{out}/com_zmp.png", dpi=90)

fig, ax = plt.subplots(figsize=(11, 3.5))
ax.plot(t, [r["fz_left_N"] for r in truth], label="left"); ax.plot(t, [r["fz_right_N"] for r in truth], label="right")
ax.set_ylabel("vertical foot force [N]"); ax.set_xlabel("simulated time [s]"); ax.legend(); ax.grid(True)
fig.tight_layout(); fig.savefig(f"{out}/feet.png", dpi=90)

names = ["L hip roll", "L hip pitch", "L knee", "L ankle", "R hip roll", "R hip pitch", "R knee", "R ankle"]
fig, ax = plt.subplots(2, 1, figsize=(11, 7), sharex=True)
for j in range(8):
    ax[0].plot(t, [r[f"tau{j}_Nm"] for r in truth], label=names[j])
    ax[1].plot(t, [r[f"mode{j}"] + 0.02 * j for r in truth], label=names[j])
ax[0].set_ylabel("drive torque [N m]"); ax[0].legend(ncol=4, fontsize=7); ax[0].grid(True)
ax[1].set_ylabel("drive mode (0 position/U-K, 1 impedance)"); ax[1].set_xlabel("simulated time [s]"); ax[1].grid(True)
fig.tight_layout(); fig.savefig(f"{out}/joints.png", dpi=90)

# side view: trunk, both legs from the hip pitch and knee angles (host convention), every 0.25 s
fig, ax = plt.subplots(figsize=(14, 3.6))
for r in truth[::25]:
    x0, z0, p = r["x_m"], r["z_m"], r["pitch_rad"]
    hip = (x0 + 0.15 * math.sin(p), z0 - 0.15 * math.cos(p))
    ax.plot([x0 - 0.3 * math.sin(-p), hip[0]], [z0 + 0.3 * math.cos(p), hip[1]], color="k", lw=2)
    for leg, col in ((0, "tab:blue"), (4, "tab:orange")):
        q2, q3 = r[f"q{leg + 1}_rad"], r[f"q{leg + 2}_rad"]
        knee = (hip[0] - l2 * math.sin(q2 + p), hip[1] - l2 * math.cos(q2 + p))
        ankle = (knee[0] - l3 * math.sin(q2 + q3 + p), knee[1] - l3 * math.cos(q2 + q3 + p))
        ax.plot([hip[0], knee[0], ankle[0]], [hip[1], knee[1], ankle[1]], color=col, lw=1)
ax.axhline(0, color="grey"); ax.set_aspect("equal"); ax.set_xlabel("x [m]"); ax.set_ylabel("z [m]")
ax.set_title("side view every 0.25 s (blue left leg, orange right)")
fig.tight_layout(); fig.savefig(f"{out}/walk_strip.png", dpi=90)

print(json.dumps({k: summary[k] for k in ("steps", "speed_mps", "trunk_roll_max_deg", "trunk_pitch_max_deg",
                                          "fallen_at_s", "frames_lost", "deadline_misses")}))
print("bars:", held)
sys.exit(1 if fallen_at is not None else 0)
