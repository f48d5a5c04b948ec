#!/usr/bin/env bash
# Checks a licd Debian package as an operator would meet it:
#   scripts/check-package.sh DEB
# its layout (binaries, unit and real-time drop-in, udev rule, conffile, DBC, docs, man pages,
# sysusers entry), Depends from the linked shared libraries, then, unpacked into a throwaway
# root (dpkg -x): every binary's --version, `licd check-config` on the shipped configuration,
# `systemd-analyze verify` of the installed unit, and lintian (when installed). An arm64 package
# is run under qemu-user (qemu-aarch64-static; LICD_ARM64_SYSROOT as its library prefix).
set -euo pipefail
deb=${1:?usage: check-package.sh DEB}
[[ -f $deb ]] || { echo "check-package: no $deb" >&2; exit 1; }
fail=0
bad() { echo "FAIL: $*"; fail=1; }

arch=$(dpkg-deb --field "$deb" Architecture)
version=$(dpkg-deb --field "$deb" Version)
run=()
if [[ $arch != "$(dpkg --print-architecture)" ]]; then
  qemu=$(command -v qemu-aarch64-static || command -v qemu-aarch64 || true)
  [[ $arch == arm64 && -n $qemu ]] || { echo "check-package: cannot run $arch binaries here" >&2; exit 1; }
  run=("$qemu" -L "${LICD_ARM64_SYSROOT:-/usr/aarch64-linux-gnu}")
fi

# Layout.
contents=$(dpkg-deb --contents "$deb" | awk '{print $6}' | sed 's#^\./#/#')
programs=(licd lic-inspect lic-sim lic-replay lic-eval lic-observability lic-subscribe)
expected=(/lib/systemd/system/licd.service /lib/udev/rules.d/60-licd-xsens.rules /etc/licd/licd.yaml
          /usr/share/licd/licd.dbc /usr/share/doc/licd/licd-realtime.conf /usr/share/doc/licd/pose-protocol.md
          /usr/share/doc/licd/copyright /usr/share/doc/licd/changelog.gz /usr/lib/sysusers.d/licd.conf)
for p in "${programs[@]}"; do expected+=("/usr/bin/$p" "/usr/share/man/man1/$p.1.gz"); done
for f in "${expected[@]}"; do grep -qx "$f" <<<"$contents" || bad "$f not in the package"; done
dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles 2>/dev/null | grep -qx /etc/licd/licd.yaml ||
  bad "/etc/licd/licd.yaml is not a conffile"

# Unpacked into a throwaway root.
root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT
dpkg -x "$deb" "$root"

# Depends names the package of every shared library a binary links (NEEDED), as dpkg-shlibdeps
# should have found them (checked where those packages are installed, i.e. natively: ldd, dpkg -S).
depends=$(dpkg-deb --field "$deb" Depends)
[[ -n $depends ]] || bad "no Depends"
if ((${#run[@]} == 0)); then
  # Direct NEEDED entries only (readelf), each resolved to its file as the loader would (ldd).
  libraries=$(for p in "${programs[@]}"; do
                bin=$root/usr/bin/$p
                for soname in $(readelf -d "$bin" | sed -n 's/.*NEEDED.*\[\(.*\)\]/\1/p'); do
                  ldd "$bin" | sed -n "s/^[[:space:]]*${soname//+/\\+} => \(\/[^ ]*\) .*/\1/p"
                done
              done | sort -u)
  for lib in $libraries; do
    pkg=$(dpkg -S "$lib" 2>/dev/null || dpkg -S "$(realpath "$lib")" 2>/dev/null || true)
    pkg=$(head -1 <<<"$pkg" | cut -d: -f1)
    [[ -n $pkg ]] || { bad "no installed package has $lib"; continue; }
    # The shlibs file may name a virtual package the library's package provides (libspdlog1.10-fmt9).
    names="$pkg $(dpkg-query -W -f='${Provides}' "$pkg" 2>/dev/null | sed 's/([^)]*)//g; s/,/ /g')"
    found=no
    for name in $names; do grep -Eq "(^|, )$name( |,|$)" <<<"$depends" && found=yes; done
    [[ $found == yes ]] || bad "Depends lacks $pkg ($lib): $depends"
  done
fi
for p in "${programs[@]}"; do
  out=$("${run[@]}" "$root/usr/bin/$p" --version 2>&1) || bad "$p --version exited $?"
  [[ $(head -1 <<<"$out") == "$p $version" ]] || bad "$p --version printed: $out"
done
echo "$("${run[@]}" "$root/usr/bin/licd" --version | tr '\n' ' ')"
"${run[@]}" "$root/usr/bin/licd" check-config "$root/etc/licd/licd.yaml" >/dev/null ||
  bad "licd check-config rejects the shipped /etc/licd/licd.yaml"
if command -v systemd-analyze >/dev/null; then
  # verify --root resolves ExecStart= in the root (the unpacked licd) and needs the units every
  # service depends on (sysinit.target, ...): the host's, copied beside the package's.
  cp -an /lib/systemd/system/. "$root/lib/systemd/system/" 2>/dev/null || true
  if ! out=$(systemd-analyze verify --root="$root" /lib/systemd/system/licd.service 2>&1) || [[ -n $out ]]; then
    bad "systemd-analyze verify of the installed unit: $out"
  fi
else
  echo "NOTE: systemd-analyze not installed; unit not verified"
fi
if command -v lintian >/dev/null; then
  lintian --fail-on error,warning --info "$deb" || bad "lintian"
else
  echo "NOTE: lintian not installed; package not linted"
fi
((fail == 0)) && echo "package ok: $deb ($arch, $version)"
exit $fail
