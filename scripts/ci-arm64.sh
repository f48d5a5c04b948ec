#!/usr/bin/env bash
# The arm64 check: cross-builds the package (scripts/package.sh --arch arm64), runs licd
# --version and the package checks from it under qemu-user, then builds the core, drivers and
# replay unit tests in the same tree and runs them under qemu-user.
#   scripts/ci-arm64.sh        (.ci/run runs it when LICD_CI_ARM64=1: docs/performance.md says why
#                               it is not in every CI run)
# The subset: tests/core, estimator, lidar, vision, vlp16, xsens, recording, camera. Left out:
# tests that start other licd executables themselves (test_*_inspect, test_sim_replay_eval,
# test_replay's lic-replay runs, the daemon's end-to-end tests): without binfmt_misc an arm64
# child process cannot start, only the test itself runs under the emulator.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
deb=$(scripts/package.sh --arch arm64)
build=build-deb-arm64
sysroot=$(sed -n 's/^LICD_ARM64_SYSROOT:[A-Z]*=//p' "$build/CMakeCache.txt")
LICD_ARM64_SYSROOT=$sysroot scripts/check-package.sh "$deb"
echo "ci-arm64: package in $(( $(date +%s) - start )) s"

cmake -S . -B "$build" -DLICD_BUILD_TESTS=ON >/dev/null
areas=(core estimator lidar vision vlp16 xsens recording camera)
targets=()
for area in "${areas[@]}"; do
  targets+=($(sed -n 's/^ *licd_add_test(\(test_[a-z0-9_]*\) .*/\1/p' "tests/$area/CMakeLists.txt" | grep -v -e inspect -e lic_replay))
done
cmake --build "$build" -j "${JOBS:-$(nproc)}" --target "${targets[@]}"
for area in "${areas[@]}"; do
  ctest --test-dir "$build/tests/$area" --output-on-failure -j "${JOBS:-$(nproc)}" --timeout 1800 \
        -E '_NOT_BUILT|[Ii]nspect'
done
echo "ci-arm64: finished in $(( $(date +%s) - start )) s"
