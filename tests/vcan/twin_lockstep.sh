#!/bin/sh
# The whole robot on the MuJoCo twin in lock-step with plantard (issue 24 item 4, issue 25 item
# 4), run inside a vcan kernel (uml_run.sh): plantar-sim-twin --lockstep and plantard --sim
# --lockstep on config/plantard_twin.toml for DURATION s of simulated time. OUT gets the twin's
# truth (truth.csv), plantard's summary (plantard.json) and log (plantard.log), the CAN log
# (out/plantard/), the walking stack's estimate (locomotion.csv), the simulator's log (sim.log).
#
#   twin_lockstep.sh BUILD_DIR SOURCE_DIR OUT DURATION [plantar-sim-twin options...]
set -u
build=$1 src=$2 out=$3 duration=$4
shift 4
mkdir -p "$out" && cd "$out" || exit 125
rm -rf out truth.csv plantard.json
"$build/sim/nodes/plantar-sim-twin" --config "$src/config/plantard_twin.toml" --lockstep \
  --duration "$duration" --truth truth.csv "$@" 2> sim.log &
sim=$!
CYCLONEDDS_URI="file://$src/config/cyclonedds-loopback.xml" \
  "$build/host/plantard/plantard" --config "$src/config/plantard_twin.toml" --sim --lockstep \
  --duration "$duration" --summary plantard.json --locomotion-log locomotion.csv > plantard.log 2>&1
rc=$?
wait $sim
sim_rc=$?
[ $rc -eq 0 ] || { echo "twin_lockstep: plantard exited $rc" >&2; tail -5 plantard.log >&2; exit $rc; }
[ $sim_rc -eq 0 ] || { echo "twin_lockstep: plantar-sim-twin exited $sim_rc" >&2; tail -5 sim.log >&2; exit $sim_rc; }
exit 0
