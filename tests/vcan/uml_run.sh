#!/bin/bash
# Runs one command inside a vcan-capable kernel and exits with the command's exit code.
#
#   uml_run.sh [--timeout S] [--mode auto|native|uml] [--workdir DIR] -- COMMAND [ARGS...]
#
# native: the running kernel has vcan -> the command runs in a throwaway network namespace
#         (unshare -n) that holds only lo and vcan0..vcan2; no real interface is touched.
# uml:    otherwise (DESIGN.md section 4): Debian's User-Mode Linux kernel boots with the host
#         file system as root (hostfs), loads can-dev, can, can-raw, vcan, brings up lo, vcan0
#         vcan1, vcan2 (MTU 72, CAN FD: left leg, right leg, feet), runs the command by absolute path from a generated init
#         script and writes its exit code to a file on the host file system.
# Exit codes: the command's; 124 timeout; 125 harness failure (no vcan, UML did not report).
set -u

timeout_s=120
mode=${PLANTAR_VCAN_MODE:-auto}
workdir=$PWD
while [ $# -gt 0 ]; do
  case "$1" in
    --timeout) timeout_s=$2; shift 2 ;;
    --mode) mode=$2; shift 2 ;;
    --workdir) workdir=$2; shift 2 ;;
    --) shift; break ;;
    *) break ;;
  esac
done
[ $# -gt 0 ] || { echo "uml_run.sh: no command" >&2; exit 125; }

vcan_setup='ip link set lo up &&
for i in vcan0 vcan1 vcan2; do ip link add dev $i type vcan && ip link set $i mtu 72 && ip link set $i up || exit 1; done'

native_vcan_works() {
  command -v unshare >/dev/null && command -v ip >/dev/null || return 1
  unshare -n sh -c 'ip link add dev plantar_probe type vcan' >/dev/null 2>&1
}

run_native() {
  # The new namespace dies with the command, taking vcan0..vcan2 with it.
  cd "$workdir" && timeout -k 5 "$timeout_s" unshare -n sh -c "$vcan_setup"' || exit 125; exec "$@"' sh "$@"
}

uml_modules_dir() {
  local ko
  ko=$(dpkg -L user-mode-linux 2>/dev/null | grep -m1 '/vcan\.ko$')
  [ -n "$ko" ] || ko=$(find /usr/lib/uml/modules -name vcan.ko 2>/dev/null | head -n1)
  [ -n "$ko" ] && echo "${ko%/drivers/net/can/vcan.ko}"
}

# Quotes a word for /bin/sh (dash): 'it'\''s'
sh_quote() { printf "'%s'" "$(printf '%s' "$1" | sed "s/'/'\\\\''/g")"; }

run_uml() {
  local kernel mods tmp init rc_file cmd arg
  kernel=$(command -v linux.uml || command -v linux) || { echo "uml_run.sh: user-mode-linux not installed" >&2; exit 125; }
  mods=$(uml_modules_dir) || { echo "uml_run.sh: UML vcan modules not found" >&2; exit 125; }
  command -v insmod >/dev/null || [ -x /usr/sbin/insmod ] || [ -x /sbin/insmod ] || { echo "uml_run.sh: insmod (kmod) missing" >&2; exit 125; }
  tmp=$(mktemp -d "${TMPDIR:-/tmp}/plantar_uml.XXXXXX")
  trap 'rm -rf "$tmp"' EXIT
  init=$tmp/init.sh
  rc_file=$tmp/exit_code
  cmd=""
  for arg in "$@"; do cmd="$cmd $(sh_quote "$arg")"; done
  cat >"$init" <<INIT
#!/bin/sh
export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
export HOME=/root LANG=C.UTF-8 PLANTAR_IN_UML=1
mount -t proc proc /proc
mount -t sysfs sysfs /sys
for m in drivers/net/can/dev/can-dev.ko net/can/can.ko net/can/can-raw.ko drivers/net/can/vcan.ko; do
  insmod $(sh_quote "$mods")/\$m 2>/dev/null || grep -q "^\$(basename \$m .ko | tr - _) " /proc/modules || echo "insmod \$m failed"
done
rc=125
if sh -c $(sh_quote "$vcan_setup"); then
  cd $(sh_quote "$workdir") && $cmd
  rc=\$?
else
  echo "uml_run.sh: vcan setup failed inside UML"
fi
echo \$rc > $(sh_quote "$rc_file")
sync
poweroff -f
INIT
  chmod +x "$init"
  # quiet: no kernel log on the console; stdin from /dev/null so UML never touches a tty.
  # grep line by line: a long run (the soak) shows its progress in a log file as it goes.
  timeout -k 5 "$timeout_s" "$kernel" mem=384M root=/dev/root rootfstype=hostfs rootflags=/ rw \
    quiet init="$init" con=null con0=fd:0,fd:1 </dev/null 2>&1 | grep --line-buffered -v -E '^(Checking|Powering off|reboot: System halted|Linux version|Kernel command line|SELinux|mmapper_init|Failed to initialize ubd)' 
  local status=${PIPESTATUS[0]}
  if [ "$status" = 124 ] || [ "$status" = 137 ]; then
    echo "uml_run.sh: timeout after ${timeout_s}s" >&2
    exit 124
  fi
  if [ ! -s "$rc_file" ]; then
    echo "uml_run.sh: UML exited ($status) without reporting the test's exit code" >&2
    exit 125
  fi
  exit "$(cat "$rc_file")"
}

case "$mode" in
  native) run_native "$@" ;;
  uml) run_uml "$@" ;;
  auto) if native_vcan_works; then run_native "$@"; else run_uml "$@"; fi ;;
  *) echo "uml_run.sh: unknown mode $mode" >&2; exit 125 ;;
esac
