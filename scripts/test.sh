#!/usr/bin/env bash
# Builds licd and runs the whole test suite. The README's test command.
#   scripts/test.sh            install missing packages, configure, build, ctest
#   BUILD_DIR=... JOBS=N       override the build directory / parallelism
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${BUILD_DIR:-build}
jobs=${JOBS:-$(nproc)}

scripts/install-deps.sh
# ccache: the package build that .ci/run makes next (scripts/package.sh) then reuses these objects.
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DLICD_WERROR=ON "${launcher[@]}"
cmake --build "$build_dir" -j "$jobs"
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" --timeout 900
