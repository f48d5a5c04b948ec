#!/usr/bin/env bash
# check_systemd_unit.sh UNIT REALTIME_DROPIN CAN_DROPIN: `systemd-analyze verify` is clean and
# `systemd-analyze security --offline=yes` rates the base unit at most 1.5, with the real-time
# drop-in at most 2.0 and with the CAN drop-in at most 1.7 (each merged in as systemd would);
# the base unit denies IP peers outside its allow list and allows no exotic socket family.
# Exit 77 (skip) without systemd-analyze.
set -euo pipefail
unit=$1
realtime_dropin=$2
can_dropin=$3
if ! command -v systemd-analyze >/dev/null; then
  echo "SKIP: systemd-analyze not installed"
  exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The daemon binary is installed later; verify needs ExecStart to exist, so point it at a stub.
mkdir -p "$work/plain" "$work/realtime" "$work/can"
sed "s#^ExecStart=[^ ]*#ExecStart=/bin/true#" "$unit" >"$work/plain/licd.service"
merge() {  # DROPIN OUT: the drop-in's [Service] settings merged before [Install]
  {
    sed -n '/^\[Install\]/q;p' "$work/plain/licd.service"
    grep -v '^\[Service\]' "$1"
    sed -n '/^\[Install\]/,$p' "$work/plain/licd.service"
  } >"$2"
}
merge "$realtime_dropin" "$work/realtime/licd.service"
merge "$can_dropin" "$work/can/licd.service"

status=0
grep -qx 'IPAddressDeny=any' "$unit" || { echo "FAIL: no IPAddressDeny=any in $unit"; status=1; }
if grep -E '^RestrictAddressFamilies=' "$unit" | grep -qvE '^RestrictAddressFamilies=(AF_INET|AF_INET6|AF_UNIX| )+$'; then
  echo "FAIL: the base unit allows more than AF_INET AF_INET6 AF_UNIX"
  status=1
fi
for variant in plain:1.5 realtime:2.0 can:1.7; do
  name=${variant%%:*}
  max_exposure=${variant##*:}
  file="$work/$name/licd.service"
  if ! out=$(systemd-analyze verify "$file" 2>&1) || [[ -n $out ]]; then
    echo "FAIL ($name): systemd-analyze verify reported:"
    echo "$out"
    status=1
  fi
  line=$(systemd-analyze security --offline=yes "$file" 2>&1 | grep 'Overall exposure level' || true)
  score=$(sed -E 's/.*: ([0-9]+\.[0-9]+).*/\1/' <<<"$line")
  if [[ -z $score ]]; then
    echo "FAIL ($name): no exposure level in systemd-analyze security output"
    status=1
  elif awk -v s="$score" -v m="$max_exposure" 'BEGIN { exit !(s > m) }'; then
    echo "FAIL ($name): exposure $score > $max_exposure"
    status=1
  else
    echo "$name: verify clean, exposure $score (limit $max_exposure)"
  fi
done
exit $status
