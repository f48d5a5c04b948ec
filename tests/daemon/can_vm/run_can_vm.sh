#!/bin/bash
# SocketCAN hardware-in-the-loop test (issue 6) in a user-mode Linux guest: this machine's
# kernel has no AF_CAN/vcan, Debian's user-mode-linux boots as an ordinary process and has them
# as modules. A lic-sim recording is made here; guest_init.sh loads can-raw and vcan, creates
# vcan0 and runs licd (this build's binary, over hostfs) replaying it at real time with
# --can-out vcan0 (classic frames) and a configured CAN FD output on the same bus, candump
# logging; check_can_capture.py then decodes the log with canmatrix against config/licd.dbc.
# Usage: run_can_vm.sh LICD LIC_SIM UML_FPREGS_SHIM LICD_DBC   (LICD_CAN_VM_KEEP=1 keeps the files)
# Exit 0 pass, 1 fail, 77 skip (no UML, or the guest cannot boot or has no SocketCAN; the
# reason is printed).
set -u
licd=$1 sim=$2 shim=$3 dbc=$4
here=$(cd "$(dirname "$0")" && pwd)
duration_s=8  # recording length, 2 s standstill included
skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*"; exit 1; }

uml=$(command -v linux.uml) || skip "linux.uml not found (Debian user-mode-linux; scripts/install-deps.sh installs it)"
for tool in candump modprobe ip; do
  command -v $tool >/dev/null || skip "$tool not found (can-utils, kmod, iproute2; scripts/install-deps.sh)"
done
release=$(ls /usr/lib/uml/modules 2>/dev/null | head -n1)
[[ -n $release ]] || skip "no UML modules in /usr/lib/uml/modules"
/usr/bin/python3 -c "import canmatrix" 2>/dev/null || skip "python3-canmatrix not installed"

dir=$(mktemp -d "${TMPDIR:-/tmp}/licd_can_vm.XXXXXX")
[[ -n ${LICD_CAN_VM_KEEP:-} ]] && echo "keeping $dir" || trap 'rm -rf "$dir"' EXIT
nice -n 5 "$sim" --out "$dir/rec" --no-camera --duration $duration_s --seed 3 >"$dir/sim.txt" 2>&1 ||
  fail "lic-sim: $(cat "$dir/sim.txt")"
{
  printf 'sensors:\n  imu: {rate_hz: 200}\n  camera: {enabled: false}\nestimator:\n'
  sed 's/^/  /' "$dir/rec/estimator.yaml"
  printf 'outputs:\n  can: [{interface: vcan0, fd: true, cycle_ms: 20}]\n'
} >"$dir/licd.yaml"

# hostfs root: the guest sees this machine's / (licd, its libraries, can-utils, $dir).
start_ns=$(date +%s%N)
LD_PRELOAD=$shim timeout -k 5 90 "$uml" mem=384M rootfstype=hostfs rootflags=/ rw uml_dir="$dir" umid=canvm \
  init="$here/guest_init.sh" canvm_dir="$dir" canvm_licd="$licd" con=null con0=fd:0,fd:1 \
  </dev/null >"$dir/console.txt" 2>&1
uml_rc=$?
elapsed_ms=$((($(date +%s%N) - start_ns) / 1000000))
guest=$(cat "$dir/guest.txt" 2>/dev/null)
echo "--- guest (UML ran $elapsed_ms ms, exit $uml_rc):"
echo "$guest"
if ! grep -q "init started" <<<"$guest"; then
  why=$(grep -B1 -m1 "Kernel panic" "$dir/console.txt" | tr '\n' ' ')  # the cause is the line before
  skip "user-mode Linux did not reach its init (exit $uml_rc): ${why:-$(tail -n1 "$dir/console.txt")}"
fi
setup=$(grep -m1 "setup failed" <<<"$guest") && skip "no SocketCAN in the UML guest: $setup"
echo "--- licd:"
cat "$dir/licd_err.txt"
grep -q "licd exit 0" <<<"$guest" || fail "licd did not run to its end in the guest (console: $(tail -n3 "$dir/console.txt"))"
/usr/bin/python3 "$here/check_can_capture.py" "$dbc" "$dir/candump.log" "$dir/rec/groundtruth.txt" $duration_s
