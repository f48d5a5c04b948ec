#!/usr/bin/env bash
# Makes an arm64 sysroot for the cross build (cmake/toolchain-arm64.cmake, LICD_ARM64_SYSROOT):
#   scripts/make-arm64-sysroot.sh DIR
# Debian 12's :arm64 OpenCV and yaml-cpp -dev packages cannot be installed next to the amd64
# ones this machine builds with (libgdal32 and libyaml-cpp-dev are not Multi-Arch: same; apt
# would remove the amd64 OpenCV -dev packages), so the arm64 libraries are downloaded with apt
# (the host's sources, architecture arm64 added) and unpacked into DIR with dpkg -x, outside
# dpkg's database. Idempotent: a DIR that already holds them is left as it is.
set -euo pipefail
dir=${1:?usage: make-arm64-sysroot.sh DIR}
stamp=$dir/.licd-sysroot
packages=(libc6-dev libstdc++-12-dev
          libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-videoio-dev
          libopencv-video-dev libopencv-features2d-dev libopencv-calib3d-dev
          libboost-dev libyaml-cpp-dev libpcap-dev libgtest-dev libgmock-dev libspdlog-dev libsystemd-dev)
headers=(libeigen3-dev libcli11-dev libnanoflann-dev)
want="${packages[*]} ${headers[*]}"
if [[ -f $stamp && $(cat "$stamp") == "$want" ]]; then
  echo "make-arm64-sysroot: $dir is up to date" >&2
  exit 0
fi
sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  $sudo dpkg --add-architecture arm64
  $sudo apt-get update -qq
fi
debs=$(mktemp -d)
trap 'rm -rf "$debs"' EXIT
mkdir -p "$debs/partial"
# --download-only resolves the arm64 dependency closure without installing (or removing) anything.
$sudo apt-get install -y -qq --download-only --no-install-recommends -o Dir::Cache::archives="$debs" \
  -o DPkg::Lock::Timeout=900 "${packages[@]/%/:arm64}" >&2
# Architecture-independent headers are skipped above when the host has them installed; the
# sysroot needs its own copy (the compiler sees only the sysroot).
(cd "$debs" && apt-get download -qq "${headers[@]}" 2>/dev/null) >&2
# shlibs lines ("libfoo 1 libfoo1 (>= 1.2)") of a package: its shlibs file, or the headers of its
# symbols file (libc6, libgcc-s1 ship only those) with the package's upstream version.
add_shlibs() {
  local members
  members=$(dpkg-deb --ctrl-tarfile "$1" | tar -t)
  if grep -qx ./shlibs <<<"$members"; then
    dpkg-deb --ctrl-tarfile "$1" | tar -xO ./shlibs
  elif grep -qx ./symbols <<<"$members"; then
    local version
    version=$(dpkg-deb --field "$1" Version | sed 's/^[0-9]*://; s/-[^-]*$//')
    dpkg-deb --ctrl-tarfile "$1" | tar -xO ./symbols |
      sed -nE "s/^(lib[^ ]+)\.so\.([^ ]+) ([^ ]+) .*/\1 \2 \3 (>= $version)/p"
  fi
}
rm -rf "$dir"
mkdir -p "$dir"
# The packages' shlibs files, for the package's Depends (dpkg-shlibdeps -L; these packages are
# not in dpkg's database, where it would look them up).
: >"$dir/.licd-shlibs"
for deb in "$debs"/*_arm64.deb "$debs"/*_all.deb; do
  [[ -e $deb ]] || continue
  dpkg -x "$deb" "$dir"
  add_shlibs "$deb" >>"$dir/.licd-shlibs"
done
# Debian 12 images are merged-/usr; the packages still ship some files under /lib.
for d in lib lib64 bin sbin; do
  mkdir -p "$dir/usr/$d"
  if [[ -d $dir/$d && ! -L $dir/$d ]]; then
    cp -a "$dir/$d/." "$dir/usr/$d/"
    rm -rf "${dir:?}/$d"
  fi
  ln -sfn "usr/$d" "$dir/$d"
done
# Absolute symbolic links (libfoo.so -> /usr/lib/...) must point into the sysroot.
find "$dir" -type l -lname '/*' | while read -r link; do
  target=$(readlink "$link")
  ln -sfn "$(realpath -m --relative-to="$(dirname "$link")" "$dir$target")" "$link"
done
echo "$want" >"$stamp"
echo "make-arm64-sysroot: $(find "$debs" -name '*_arm64.deb' | wc -l) arm64 packages in $dir ($(du -sh "$dir" | cut -f1))" >&2
