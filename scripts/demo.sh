#!/usr/bin/env bash
# licd demo: simulate the built-in room sequence (IMU, VLP-16, camera), replay it in real time
# through the daemon (driver, camera-tracker, estimator and output threads; real UDP pose
# datagrams) while lic-subscribe prints the stream, then score the trajectory against the
# simulator's ground truth.
#
#   scripts/demo.sh [OUT_DIR]        (default: ./demo-out; build tree: ./build-demo)
#
# On a fresh clone it installs the missing Debian packages and builds the four tools first.
# Measured from a fresh clone: see README.md (demo) and docs/licd.md.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$PWD/demo-out}"
build="${LICD_DEMO_BUILD:-$repo/build-demo}"
jobs="${LICD_DEMO_JOBS:-2}"
duration="${LICD_DEMO_DURATION:-30}"
port="${LICD_DEMO_PORT:-5600}"
start=$(date +%s)

LICD_NO_NPM=1 "$repo/scripts/install-deps.sh"  # (node-mavlink is for the tests only)

cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DLICD_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j"$jobs" --target lic-sim licd lic-subscribe lic-eval
echo "demo: built in $(( $(date +%s) - start )) s"

rec="$out/recording"
rm -rf "$rec"
mkdir -p "$out"
echo "demo: simulating ${duration} s of the built-in room path (IMU, VLP-16, camera)"
"$build/tools/sim/lic-sim" --out "$rec" --world room --duration "$duration" --seed 1 > "$out/sim.txt"

echo "demo: licd --replay in real time -> UDP 127.0.0.1:$port; lic-subscribe prints one pose a second"
"$build/daemon/lic-subscribe" --port "$port" --bind 127.0.0.1 --every 200 --idle 3 --timeout $(( duration + 120 )) \
  2> "$out/subscribe.txt" &
subscriber=$!
"$build/daemon/licd" --config "$rec/estimator.yaml" --replay "$rec" --speed 1 --udp-out "127.0.0.1:$port" \
  --status-socket "$out/licd-status.sock" --trajectory-out "$out/EST.txt" 2> "$out/licd.txt"
wait "$subscriber" || true
grep -h "licd: stopped\|licd: latency" "$out/licd.txt" | sed "s/^<[0-9]>/demo: /"
sed "s/^/demo: /" "$out/subscribe.txt" | grep "received" || true

echo "demo: evaluating"
"$build/tools/eval/lic-eval" --groundtruth "$rec/groundtruth.txt" --estimate "$out/EST.txt" \
  --plots "$out/plots" --json "$out/eval.json" > "$out/eval.txt"
echo "demo: ATE: $(grep -m1 "ATE (" "$out/eval.txt" | sed "s/^ *//")"
echo "demo: trajectory plot: $out/plots/trajectory_topview.png"
echo "demo: done in $(( $(date +%s) - start )) s"
