#!/usr/bin/env bash
# Installs every build and test dependency of licd from Debian packages.
# Idempotent: packages already present are skipped by apt-get.
#   scripts/install-deps.sh                    what the native build and the tests need
#   scripts/install-deps.sh --arm64 SYSROOT    in addition, the arm64 cross build's: the cross
#                                              compiler, qemu-user and the arm64 libraries in SYSROOT
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git clang libclang-rt-14-dev
  libeigen3-dev libnanoflann-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libopencv-videoio-dev libopencv-video-dev libopencv-features2d-dev libopencv-calib3d-dev
  libboost-dev libyaml-cpp-dev libpcap-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libspdlog-dev libsystemd-dev
  libpng-dev zlib1g-dev     # PNG checks and decoding (camera images)
  libssl-dev                # libcrypto: MAVLink 2 message signing, HMAC-SHA256 of pose datagrams
  socat tcpdump python3 python3-matplotlib python3-yaml
  python3-canmatrix nodejs
  libbz2-dev liblz4-dev libzstd-dev libsqlite3-dev      # ROS bag readers (drivers/bag)
  python3-rosbag python3-roslz4 python3-sensor-msgs python3-pil  # ROS 1 bags written in tests/bags
  user-mode-linux can-utils kmod iproute2   # SocketCAN test in a UML guest (tests/daemon/can_vm)
  help2man lintian ccache                   # man pages from --help; the package's lint; objects shared by test and package builds
)

arm64_sysroot=""
if [[ ${1:-} == --arm64 ]]; then
  arm64_sysroot=${2:?--arm64 needs the sysroot directory}
  packages+=(crossbuild-essential-arm64 qemu-user-static)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
else
  echo "install-deps: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# npm packages of the daemon's decoder tests (node-mavlink), pinned by package-lock.json.
js_dir="$(dirname "$0")/../tests/daemon/js"
if [[ -z ${LICD_NO_NPM:-} && ! -d $js_dir/node_modules/node-mavlink ]]; then  # the demo needs no npm
  command -v npm >/dev/null || DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq npm || true
  (cd "$js_dir" && npm ci --no-audit --no-fund --loglevel=error) ||
    echo "install-deps: npm ci in tests/daemon/js failed; the MAVLink decoder test will skip"
fi
# npm packages of the bag tests (@mcap/core, @foxglove/rosmsg2-serialization: reference MCAP/CDR writers).
bags_js_dir="$(dirname "$0")/../tests/bags/js"
if [[ -z ${LICD_NO_NPM:-} && ! -d $bags_js_dir/node_modules/@mcap/core ]]; then
  command -v npm >/dev/null || DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq npm || true
  (cd "$bags_js_dir" && npm ci --no-audit --no-fund --loglevel=error) ||
    echo "install-deps: npm ci in tests/bags/js failed; the MCAP writer tests will skip"
fi

if [[ -n $arm64_sysroot ]]; then
  "$(dirname "$0")/make-arm64-sysroot.sh" "$arm64_sysroot"
fi
