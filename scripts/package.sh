#!/usr/bin/env bash
# Builds the Debian package of licd and prints its path:
#   scripts/package.sh [--arch amd64|arm64] [--build-dir DIR]
# writes DIR/deb/licd_<version>_<arch>.deb (DIR: build-deb-<arch>). The build is its own
# (prefix /usr, units in /lib, no tests or benchmarks); arm64 is cross-built with
# cmake/toolchain-arm64.cmake (docs/packaging.md says what that needs). Progress goes to stderr,
# only the path to stdout.
set -euo pipefail
cd "$(dirname "$0")/.."

usage() { sed -n '2,7s/^# \{0,1\}//p' "$0"; }
native=$(dpkg --print-architecture)
arch=$native
build_dir=""
while (($#)); do
  case $1 in
    --arch) arch=${2:?--arch needs amd64 or arm64}; shift 2 ;;
    --build-dir) build_dir=${2:?--build-dir needs a directory}; shift 2 ;;
    -h | --help) usage; exit 0 ;;
    *) echo "package.sh: unknown argument $1" >&2; usage >&2; exit 64 ;;
  esac
done
case $arch in amd64 | arm64) ;; *) echo "package.sh: --arch amd64 or arm64, not $arch" >&2; exit 64 ;; esac
# One directory level below the tree, like build/: ccache (base_dir) then shares the objects.
build_dir=${build_dir:-build-deb-$arch}

args=(-G Ninja -DCMAKE_BUILD_TYPE=Release -DLICD_WERROR=ON
      -DCMAKE_INSTALL_PREFIX=/usr -DLICD_SYSTEMD_UNIT_DIR=/lib/systemd/system -DLICD_UDEV_RULES_DIR=/lib/udev/rules.d
      -DLICD_BUILD_TESTS=OFF -DLICD_BUILD_BENCHMARKS=OFF -DLICD_DEB_ARCH="$arch")
if command -v ccache >/dev/null; then args+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
if [[ $arch != "$native" ]]; then
  toolchain=cmake/toolchain-$arch.cmake
  [[ -f $toolchain ]] || { echo "package.sh: no $toolchain for a cross build" >&2; exit 1; }
  # The cross compiler, qemu-user and the target's libraries (a sysroot, docs/performance.md).
  sysroot=${LICD_ARM64_SYSROOT:-$PWD/build-sysroot-$arch}
  scripts/install-deps.sh --arm64 "$sysroot" >&2
  args+=(-DCMAKE_TOOLCHAIN_FILE="$PWD/$toolchain" -DLICD_ARM64_SYSROOT="$sysroot")
  export DEB_HOST_ARCH=$arch  # dpkg-shlibdeps reads the binaries with the target's objdump
fi

echo "package.sh: configuring $build_dir ($arch)" >&2
cmake -S . -B "$build_dir" "${args[@]}" >&2
echo "package.sh: building" >&2
cmake --build "$build_dir" -j "${JOBS:-$(nproc)}" >&2
echo "package.sh: cpack" >&2
(cd "$build_dir" && cpack -G DEB) >&2
version=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build_dir/CMakeCache.txt")
deb=$build_dir/deb/licd_${version}_${arch}.deb
[[ -f $deb ]] || { echo "package.sh: cpack wrote no $deb" >&2; exit 1; }
echo "$deb"
