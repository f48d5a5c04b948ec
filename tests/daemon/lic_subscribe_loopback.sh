#!/usr/bin/env bash
# lic-subscribe on loopback: binary and JSON streams arrive complete, printed as JSON lines,
# with no CRC errors and no gaps (--strict); a short stream makes --count fail with status 2.
# With --key: HMAC-signed datagrams (licd's and Python's hmac, an independent implementation)
# are accepted, forged and unauthenticated ones rejected and counted (exit 1); a key file
# readable by others is refused.
set -euo pipefail
subscribe=$1
fixture=$2
seed_datagram=${3:-}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

run_case() {  # format port
  local format=$1 port=$2
  "$subscribe" --bind 127.0.0.1 --port "$port" --count 20 --timeout 10 --strict \
    >"$out/$format.out" 2>"$out/$format.err" &
  local pid=$!
  for _ in $(seq 100); do  # until the socket is bound (up to 10 s on a loaded machine)
    grep -q listening "$out/$format.err" 2>/dev/null && break
    sleep 0.1
  done
  "$fixture" udp 127.0.0.1 "$port" 20 "$format"
  wait "$pid" || { echo "lic-subscribe failed for $format:"; cat "$out/$format.err"; exit 1; }
  local lines
  lines=$(grep -c '"type":"licd.pose"' "$out/$format.out")
  [[ $lines -eq 20 ]] || { echo "$format: printed $lines poses, expected 20"; exit 1; }
  grep -q 'received 20 valid 20 invalid 0 (crc 0) lost 0' "$out/$format.err" ||
    { echo "$format: unexpected summary: $(cat "$out/$format.err")"; exit 1; }
  grep -q '"seq":119,' "$out/$format.out" || { echo "$format: last pose missing"; exit 1; }
}

base=$((20000 + RANDOM % 20000))
run_case binary "$base"
run_case json "$((base + 1))"

# Fewer poses than asked for before the timeout: exit status 2.
set +e
"$subscribe" --bind 127.0.0.1 --port "$((base + 2))" --count 5 --timeout 0.5 --quiet 2>/dev/null
status=$?
set -e
[[ $status -eq 2 ]] || { echo "expected exit status 2 on timeout, got $status"; exit 1; }
# Authentication (docs/pose-protocol.md): only datagrams signed with the key are valid.
key="$out/pose.key"
python3 -c 'import os, sys; sys.stdout.buffer.write(os.urandom(32))' >"$key"
chmod 600 "$key"
port=$((base + 3))
"$subscribe" --bind 127.0.0.1 --port "$port" --key "$key" --count 21 --timeout 10 \
  >"$out/auth.out" 2>"$out/auth.err" &
pid=$!
for _ in $(seq 100); do
  grep -q listening "$out/auth.err" 2>/dev/null && break
  sleep 0.1
done
"$fixture" udp 127.0.0.1 "$port" 4 binary            # unauthenticated
"$fixture" udp 127.0.0.1 "$port" 3 "forged=$key"     # altered after signing
if [[ -n $seed_datagram ]]; then                      # signed by Python's hmac module
  python3 - "$key" "$seed_datagram" "$port" <<'PY'
import hashlib, hmac, socket, struct, sys
key = open(sys.argv[1], "rb").read()
if key.endswith(b"\n"):
    key = key[:-1]
datagram = open(sys.argv[2], "rb").read()
trailer = struct.pack("<II", 0x4143494C, struct.unpack("<I", hashlib.sha256(key).digest()[:4])[0])
signed = datagram + trailer + hmac.new(key, datagram + trailer, hashlib.sha256).digest()
socket.socket(socket.AF_INET, socket.SOCK_DGRAM).sendto(signed, ("127.0.0.1", int(sys.argv[3])))
PY
  want=21
else
  want=20
fi
"$fixture" udp 127.0.0.1 "$port" 20 "signed=$key"
if [[ $want -eq 20 ]]; then "$fixture" udp 127.0.0.1 "$port" 1 "signed=$key"; fi
set +e
wait "$pid"
status=$?
set -e
[[ $status -eq 1 ]] || { echo "auth: expected exit status 1 (invalid datagrams), got $status"; cat "$out/auth.err"; exit 1; }
grep -q 'received 28 valid 21 invalid 7 (crc 0) lost [0-9]* out-of-order [0-9]* unauthenticated 4 forged 3' "$out/auth.err" ||
  { echo "auth: unexpected summary: $(cat "$out/auth.err")"; exit 1; }
[[ $(grep -c '"type":"licd.pose"' "$out/auth.out") -eq 21 ]] || { echo "auth: printed poses differ from 21"; exit 1; }
grep -q 'rejected: forged' "$out/auth.err" || { echo "auth: forged datagrams not named"; exit 1; }
chmod 644 "$key"
if "$subscribe" --port "$((base + 4))" --key "$key" --count 1 --timeout 0.2 2>"$out/mode.err"; then
  echo "auth: a world-readable key file was accepted"; exit 1
fi
grep -q 'mode 0644' "$out/mode.err" || { echo "auth: refusal does not name the mode: $(cat "$out/mode.err")"; exit 1; }

echo "lic-subscribe loopback: binary and JSON streams complete, timeout detected, forged and unauthenticated datagrams rejected"
