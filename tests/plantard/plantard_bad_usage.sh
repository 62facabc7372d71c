#!/bin/bash
# plantard's command line refuses bad values with exit 2 and a message naming the option, before
# it reads a configuration or opens anything (issue 11, "Bad input").
#   plantard_bad_usage.sh PLANTARD
set -u
plantard=$1
failures=0
expect_refused() {  # the message expected on stderr, then the arguments
  local expected=$1 err rc
  shift
  err=$("$plantard" "$@" 2>&1 >/dev/null)
  rc=$?
  if [ $rc -ne 2 ] || [[ "$err" != *"$expected"* ]]; then
    echo "FAIL: plantard $* -> exit $rc, stderr: ${err%%$'\n'*} (expected exit 2 and '$expected')"
    failures=$((failures + 1))
  fi
}
expect_refused "--nice must be a whole number -20..19" --config /nonexistent.toml --nice 20
expect_refused "--nice must be a whole number -20..19" --config /nonexistent.toml --nice -21
expect_refused "--nice must be a whole number -20..19" --config /nonexistent.toml --nice 1.5
expect_refused "--nice: not a number: 'x'" --config /nonexistent.toml --nice x
expect_refused "--duration: not a number >= 0: '-1'" --config /nonexistent.toml --duration -1
expect_refused "--duration: not a number >= 0: 'inf'" --config /nonexistent.toml --duration inf
expect_refused "unknown option --bogus" --config /nonexistent.toml --bogus
expect_refused "--config is required" --duration 1
[ $failures -eq 0 ] && echo "plantard_bad_usage: 8 bad command lines refused"
exit $failures
