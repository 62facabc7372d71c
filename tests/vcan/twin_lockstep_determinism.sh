#!/bin/sh
# vcan.twin_lockstep_determinism (issue 24 item 4): the whole robot on the MuJoCo twin in
# lock-step through plantard, twice with the same seed; the two CAN logs (every frame, stamped
# with the simulated time) and the twin's truth must be identical byte for byte, and the robot
# must have been walking (plantard's walking stack in its walk phase, the trunk advanced).
#
#   twin_lockstep_determinism.sh BUILD_DIR SOURCE_DIR OUT DURATION
set -u
build=$1 src=$2 out=$3 duration=$4
here=$(dirname "$0")
for run in a b; do
  /bin/sh "$here/twin_lockstep.sh" "$build" "$src" "$out/$run" "$duration" --seed 7 || exit 1
done
cat "$out"/a/out/plantard/*.log > "$out/a.can"
cat "$out"/b/out/plantard/*.log > "$out/b.can"
frames=$(wc -l < "$out/a.can")
echo "run a: $frames frames logged; run b: $(wc -l < "$out/b.can")"
[ "$frames" -gt 1000 ] || { echo "FAIL: too few frames" >&2; exit 1; }
cmp "$out/a.can" "$out/b.can" || { echo "FAIL: the CAN logs differ" >&2; exit 1; }
cmp "$out/a/truth.csv" "$out/b/truth.csv" || { echo "FAIL: the twin's truth differs" >&2; exit 1; }
grep -q 'phase=walk' "$out/a/plantard.log" || { echo "FAIL: the walking stack never walked" >&2; exit 1; }
echo "PASS: identical CAN logs ($frames frames) and truth in two lock-step runs"
