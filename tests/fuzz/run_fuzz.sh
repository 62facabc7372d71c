#!/bin/bash
# Builds every libFuzzer target (clang++ -fsanitize=fuzzer,address,undefined) and runs each on a
# copy of its committed seed corpus; prints executions per target.
#   tests/fuzz/run_fuzz.sh [--time S] [--build-dir DIR] [--min-execs N]
# --min-execs N: exit 1 if any target ran fewer than N executions (CI uses it).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
time_s=60
build=$repo/build/fuzz
min_execs=0
while [ $# -gt 0 ]; do
  case "$1" in
    --time) time_s=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    --min-execs) min_execs=$2; shift 2 ;;
    *) echo "usage: $0 [--time S] [--build-dir DIR] [--min-execs N]" >&2; exit 2 ;;
  esac
done
cxx=${PLANTAR_FUZZ_CXX:-$(command -v clang++ || true)}
if [ -z "$cxx" ] || ! echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long){return 0;}' |
     "$cxx" -x c++ -fsanitize=fuzzer - -o /dev/null 2>/dev/null; then
  echo "run_fuzz.sh: clang++ with -fsanitize=fuzzer not available (install clang, libclang-rt-dev)" >&2
  exit 77
fi
mkdir -p "$build/gen/plantar/can"
python3 "$repo/can_defs/gen_codec.py" "$repo/can_defs/plantar.dbc" "$build/gen/plantar/can/messages.hpp"
flags=(-std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -I"$repo/can_defs/include" -I"$build/gen" -I"$repo/host/can/include")
declare -A sources=(
  [fuzz_can_decode]="$here/fuzz_can_decode.cpp"
  [fuzz_e2e]="$here/fuzz_e2e.cpp"
  [fuzz_candump_log]="$here/fuzz_candump_log.cpp $repo/host/can/src/candump_log.cpp"
)
status=0
for target in fuzz_can_decode fuzz_e2e fuzz_candump_log; do
  # shellcheck disable=SC2086
  "$cxx" "${flags[@]}" ${sources[$target]} -o "$build/$target"
  work=$build/corpus/$target
  rm -rf "$work" && mkdir -p "$work" && cp "$here/corpus/$target/"* "$work/" 2>/dev/null || true
  log=$build/$target.log
  "$build/$target" -max_total_time="$time_s" -print_final_stats=1 "$work" >"$log" 2>&1 || {
    echo "$target: FAILED (see $log)"; tail -30 "$log"; status=1; continue; }
  execs=$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')
  echo "$target: $execs executions in ${time_s}s"
  if [ "${execs:-0}" -lt "$min_execs" ]; then
    echo "$target: fewer than $min_execs executions"; status=1
  fi
done
exit $status
