#!/bin/bash
# Builds every libFuzzer target (clang++ -fsanitize=fuzzer,address,undefined) and runs each on a
# copy of its committed seed corpus; prints executions per target. docs/fuzzing.md lists them.
#   tests/fuzz/run_fuzz.sh [--time S | --runs N] [--build-dir DIR] [--min-execs N] [--only T1,T2]
# --runs N: run each target for exactly N executions (however long it takes) instead of S seconds.
# --min-execs N: exit 1 if any target ran fewer than N executions.
# --only: run these targets only (names as below, without the fuzz_ prefix or with it).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
time_s=60
build=$repo/build/fuzz
min_execs=0
runs=0
only=""
while [ $# -gt 0 ]; do
  case "$1" in
    --time) time_s=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    --min-execs) min_execs=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    *) echo "usage: $0 [--time S] [--build-dir DIR] [--min-execs N] [--only T1,T2]" >&2; exit 2 ;;
  esac
done
cxx=${PLANTAR_FUZZ_CXX:-$(command -v clang++ || true)}
if [ -z "$cxx" ] || ! echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long){return 0;}' |
     "$cxx" -x c++ -fsanitize=fuzzer - -o /dev/null 2>/dev/null; then
  echo "run_fuzz.sh: clang++ with -fsanitize=fuzzer not available (install clang, libclang-rt-dev)" >&2
  exit 77
fi

# Generated headers the targets include (the CMake build makes the same ones).
gen=$build/gen
mkdir -p "$gen/plantar/can" "$gen/plantar/motor_driver" "$gen/plantar/imu_board"
python3 "$repo/can_defs/gen_codec.py" "$repo/can_defs/plantar.dbc" "$gen/plantar/can/messages.hpp"
python3 "$repo/firmware/motor_driver/gen_config.py" "$repo/config/joint_m107.toml" \
  "$repo/config/motor_driver.toml" "$gen/plantar/motor_driver/config_defaults.hpp"
python3 "$repo/firmware/imu_board/gen_config.py" "$repo/config/imu_board.toml" \
  "$gen/plantar/imu_board/config_defaults.hpp"

includes=()
for d in can_defs/include host/can/include host/sole/include host/softfoot/include \
         host/plantard/include host/gait/include host/mpc/include host/qp/include common/include \
         sim/include firmware/node/include firmware/motor_driver/include firmware/imu_board/include \
         firmware/boot/include hw/include hw/sim/include host/flash/include; do
  includes+=(-I"$repo/$d")
done
# toml++ as the project links it: Debian's shared library (TOML_HEADER_ONLY=0). Compiled into
# the target instead, toml++ 3.3.0's parser asserts on malformed table headers such as "[=" in
# builds without NDEBUG (upstream marzer/tomlplusplus#301); the shipped library reports a
# parse_error (tests/fuzz/corpus/fuzz_plantard_config/toml_assert_table_header).
flags=(-std=c++20 -O1 -g1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -I"$gen" "${includes[@]}" -isystem /usr/include/eigen3
       -DTOML_HEADER_ONLY=0 -DTOML_SHARED_LIB=1
       -DPLANTAR_CONFIG_DIR=\"$repo/config\" -DPLANTAR_SOURCE_DIR=\"$repo\")
r=$repo
sole=$(echo "$r"/host/sole/src/*.cpp)
# load_config reads the files the configuration names: the SoftFoot model, the sole config and
# the walking MPC's gait file.
plantard_config="$r/host/plantard/src/config.cpp $r/host/softfoot/src/model_config.cpp $sole
                 $r/host/gait/src/config.cpp"
sim_flash=$r/hw/sim/src/sim_flash.cpp
declare -A sources=(
  [fuzz_can_decode]="$here/fuzz_can_decode.cpp"
  [fuzz_e2e]="$here/fuzz_e2e.cpp"
  [fuzz_candump_log]="$here/fuzz_candump_log.cpp $r/host/can/src/candump_log.cpp"
  [fuzz_mesh_gmsh]="$here/fuzz_mesh_gmsh.cpp $r/host/sole/src/mesh_io.cpp $r/host/sole/src/mesh.cpp $r/host/sole/src/element.cpp"
  [fuzz_mesh_tetgen]="$here/fuzz_mesh_tetgen.cpp $r/host/sole/src/mesh_io.cpp $r/host/sole/src/mesh.cpp $r/host/sole/src/element.cpp"
  [fuzz_plantard_config]="$here/fuzz_plantard_config.cpp $plantard_config"
  [fuzz_command_gate]="$here/fuzz_command_gate.cpp $plantard_config $r/host/plantard/src/command_gate.cpp"
  [fuzz_param_write]="$here/fuzz_param_write.cpp $r/firmware/motor_driver/src/parameters.cpp"
  [fuzz_boot_update]="$here/fuzz_boot_update.cpp $r/firmware/boot/src/image.cpp $r/firmware/boot/src/update_server.cpp $sim_flash $r/host/flash/src/image_file.cpp"
  [fuzz_sim_config]="$here/fuzz_sim_config.cpp $r/sim/src/pmsm_joint_params.cpp $r/sim/src/imu_sensor_params.cpp $r/sim/src/panda_params.cpp $r/sim/src/softfoot_params.cpp $sole"
  [fuzz_imu_config]="$here/fuzz_imu_config.cpp $r/firmware/imu_board/src/imu_board_node.cpp $r/firmware/imu_board/src/acquisition.cpp $r/firmware/imu_board/src/mpu9250_driver.cpp $sim_flash"
)
all_targets=(fuzz_can_decode fuzz_e2e fuzz_candump_log fuzz_mesh_gmsh fuzz_mesh_tetgen
             fuzz_plantard_config fuzz_command_gate fuzz_param_write fuzz_boot_update
             fuzz_sim_config fuzz_imu_config)
targets=()
if [ -n "$only" ]; then
  for t in ${only//,/ }; do
    t=fuzz_${t#fuzz_}
    [ -n "${sources[$t]:-}" ] || { echo "run_fuzz.sh: no target $t" >&2; exit 2; }
    targets+=("$t")
  done
else
  targets=("${all_targets[@]}")
fi

# Every source is compiled once (shared by the targets that use it), two at a time (the machine
# has two cores), again only when it or a header it includes changed; then each target links.
objdir=$build/obj
mkdir -p "$objdir"
object_of() { local rel=${1#"$repo"/}; echo "$objdir/${rel//\//_}.o"; }
stale() {  # object, source: missing, or older than the source or one of its headers
  [ -f "$1" ] && [ -f "$1.d" ] || return 0
  local dep
  for dep in $(sed -e 's/^[^:]*://' -e 's/\\$//' "$1.d"); do
    [ "$dep" -nt "$1" ] && return 0
  done
  return 1
}
compile() {
  local obj
  obj=$(object_of "$1")
  stale "$obj" || return 0
  "$cxx" "${flags[@]}" -MMD -MF "$obj.d" -c "$1" -o "$obj" 2>"$obj.log" || {
    echo "build FAILED: $1"; cat "$obj.log"; return 1; }
}
declare -A unique=()
for t in "${targets[@]}"; do
  for src in ${sources[$t]}; do unique[$src]=1; done
done
pids=()
for src in "${!unique[@]}"; do
  compile "$src" & pids+=($!)
  if [ ${#pids[@]} -ge 2 ]; then wait "${pids[0]}" || exit 1; pids=("${pids[@]:1}"); fi
done
for p in "${pids[@]}"; do wait "$p" || exit 1; done
for t in "${targets[@]}"; do
  objects=()
  for src in ${sources[$t]}; do objects+=("$(object_of "$src")"); done
  "$cxx" "${flags[@]}" "${objects[@]}" -ltomlplusplus -o "$build/$t"
done

status=0
for target in "${targets[@]}"; do
  work=$build/corpus/$target
  rm -rf "$work" && mkdir -p "$work" && cp "$here/corpus/$target/"* "$work/" 2>/dev/null || true
  log=$build/$target.log
  # Findings are written next to the log (crash-*, leak-*, timeout-*).
  limit=(-max_total_time="$time_s")
  [ "$runs" -gt 0 ] && limit=(-runs="$runs")
  start=$(date +%s)
  "$build/$target" "${limit[@]}" -print_final_stats=1 -artifact_prefix="$build/$target-" \
    "$work" >"$log" 2>&1 || {
    echo "$target: FAILED (see $log)"; tail -30 "$log"; status=1; continue; }
  execs=$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')
  echo "$target: $execs executions in $(( $(date +%s) - start ))s"
  if [ "${execs:-0}" -lt "$min_execs" ]; then
    echo "$target: fewer than $min_execs executions"; status=1
  fi
done
exit $status
