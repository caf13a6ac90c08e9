#!/bin/bash
# The Debian package on a fresh Debian 12 (issue 13, "must show"): builds the .deb from a build
# folder (cpack, as tests/install does), makes a bookworm root with debootstrap, installs the
# package there with `apt install ./sam_*.deb` (which pulls LibTorch, OpenCV, GDAL... from the
# Debian archive), then in that root runs `sam-read --type sketch` on examples/cross/cross.png
# with the installed models and `man sam-read`. Prints the time and disk each step took.
#
#   eval/deb_fresh_root.sh [BUILD [WORK]]     (as root; BUILD default build/, WORK default
#                                              /var/tmp/sam-deb-fresh-root)
#   SAM_DEB=path/sam_0.1.0_amd64.deb eval/deb_fresh_root.sh   (a package made before; no cpack)
#
# Needs root (debootstrap, chroot, mount), debootstrap (apt-get install debootstrap) and the
# Debian archive: the mirror is the one in /etc/apt/sources.list* (deb.debian.org otherwise).
# Not a CI test: about 10 min and 2 GB (eval/README.md has the figures). WORK/base keeps the
# debootstrap result between runs (delete it for a new download); WORK/root is made afresh
# from it on every run, so each run installs into a root that has never seen sam.
set -euo pipefail

src=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$src/build}" && pwd)
work=${2:-/var/tmp/sam-deb-fresh-root}
suite=bookworm

fail() { echo "deb_fresh_root: $*" >&2; exit 1; }
[ "$(id -u)" = 0 ] || fail "needs root (debootstrap, chroot)"
command -v debootstrap >/dev/null || fail "debootstrap missing: apt-get install debootstrap"
[ -f "$build/CPackConfig.cmake" ] || fail "$build is not a configured build folder (no CPackConfig.cmake)"
mkdir -p "$work"

# The Debian mirror the host uses (deb822 .sources or one-line .list), else deb.debian.org.
mirror=$(grep -hs -E '^(URIs:|deb )' /etc/apt/sources.list /etc/apt/sources.list.d/*.sources \
           /etc/apt/sources.list.d/*.list 2>/dev/null | grep -o -E 'https?://[^ ]*/debian/?' | head -1 || true)
mirror=${mirror:-http://deb.debian.org/debian}
security=${mirror%/debian*}/debian-security

step_start=$SECONDS
step() { echo "== $* ($((SECONDS - step_start)) s since start)" >&2; }
size() { du -sh --apparent-size "$1" 2>/dev/null | cut -f1; }

if [ -n "${SAM_DEB:-}" ]; then
  deb=$(cd "$(dirname "$SAM_DEB")" && pwd)/$(basename "$SAM_DEB")
  [ -f "$deb" ] || fail "SAM_DEB=$SAM_DEB: no such file"
  echo "using $deb (SAM_DEB; no cpack)" >&2
else
  step "cpack -G DEB from $build"
  t=$SECONDS
  rm -rf "$work/pkg"
  # cpack builds the preinstall target first: under the shared build lock when there is one.
  lock=()
  [ -e /tmp/sam-build.lock ] && lock=(flock /tmp/sam-build.lock)
  "${lock[@]}" cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/pkg" >"$work/cpack.log" 2>&1 \
    || { tail -20 "$work/cpack.log" >&2; fail "cpack failed (log: $work/cpack.log)"; }
  deb=$(ls "$work"/pkg/sam_*_amd64.deb | head -1)
  echo "cpack: $((SECONDS - t)) s, $(size "$deb") $(basename "$deb")" >&2
fi
echo "Maintainer: $(dpkg-deb -f "$deb" Maintainer)" >&2
echo "Depends: $(dpkg-deb -f "$deb" Depends)" >&2

if [ ! -f "$work/base/.sam-debootstrap-done" ]; then
  step "debootstrap --variant=minbase $suite from $mirror"
  t=$SECONDS
  rm -rf "$work/base"
  debootstrap --variant=minbase "$suite" "$work/base" "$mirror" >"$work/debootstrap.log" 2>&1 \
    || { tail -20 "$work/debootstrap.log" >&2; fail "debootstrap failed (log: $work/debootstrap.log)"; }
  touch "$work/base/.sam-debootstrap-done"
  echo "debootstrap: $((SECONDS - t)) s, $(size "$work/base")" >&2
else
  echo "reusing $work/base (debootstrap of an earlier run; delete it to download again)" >&2
fi

root=$work/root
cleanup() {
  for m in "$root/proc" "$root/sys" "$root/dev/pts" "$root/dev"; do
    mountpoint -q "$m" 2>/dev/null && umount -l "$m" || true
  done
}
trap cleanup EXIT
cleanup
rm -rf "$root"
cp -a "$work/base" "$root"
before=$(du -sxm "$root" | cut -f1)
# The same archive as a stock Debian 12: main, updates and security.
cat >"$root/etc/apt/sources.list" <<EOF
deb $mirror $suite main
deb $mirror $suite-updates main
deb $security $suite-security main
EOF
cp /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null || true
mount -t proc proc "$root/proc"
mount --bind /dev "$root/dev"
mount -t sysfs sys "$root/sys" 2>/dev/null || true
in_root() { chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 \
              DEBIAN_FRONTEND=noninteractive "$@"; }

step "apt install ./$(basename "$deb") (and man-db, for man) in the fresh root"
t=$SECONDS
cp "$deb" "$root/tmp/"
in_root apt-get update >"$work/apt.log" 2>&1 || { tail -20 "$work/apt.log" >&2; fail "apt-get update failed"; }
in_root apt-get install -y --no-install-recommends "/tmp/$(basename "$deb")" man-db >>"$work/apt.log" 2>&1 \
  || { tail -30 "$work/apt.log" >&2; fail "apt install of the .deb failed (log: $work/apt.log)"; }
packages=$(in_root dpkg-query -W -f '.\n' | wc -l)
echo "apt install: $((SECONDS - t)) s, $packages packages in the root; root grew from $before MB to" \
     "$(du -sxm "$root" | cut -f1) MB (apt cache $(du -sxm "$root/var/cache/apt/archives" | cut -f1) MB)" >&2

step "sam-read --type sketch on examples/cross/cross.png with the installed models"
cp "$src/examples/cross/cross.png" "$root/tmp/cross.png"
[ ! -e "$root/$src" ] || fail "the source tree is visible in the root: the test would not be fresh"
in_root sam-read --version >&2
# -v: the log names the models it loaded, which must be the installed ones. (LibTorch needs
# /proc: without it sam-read fails with "cpuinfo initialization failed".)
in_root sam-read -v --type sketch /tmp/cross.png -o /tmp/cross.graphml 2>"$work/sam-read.log" \
  || { cat "$work/sam-read.log" >&2; fail "sam-read failed in the fresh root"; }
cat "$work/sam-read.log" >&2
grep -q "node model /usr/share/sam/models/sketch_node.pt" "$work/sam-read.log" \
  && grep -q "edge model /usr/share/sam/models/sketch_edge.pt" "$work/sam-read.log" \
  || fail "sam-read did not load the installed models from /usr/share/sam/models"
nodes=$(grep -c '<node ' "$root/tmp/cross.graphml" || true)
edges=$(grep -c '<edge ' "$root/tmp/cross.graphml" || true)
[ "$nodes" -gt 0 ] || fail "sam-read wrote no nodes"
echo "sam-read: $nodes nodes, $edges edges in /tmp/cross.graphml" >&2
in_root sam-model info /usr/share/sam/models/sketch_node.pt 2>&1 | head -3 >&2 || true

step "man sam-read"
in_root man -P cat sam-read 2>"$work/man.log" | head -12 >"$work/man.txt" || true
cat "$work/man.txt"
grep -q "sam-read" "$work/man.txt" || { cat "$work/man.log" >&2; fail "man sam-read shows nothing"; }

step "done: $((SECONDS - step_start)) s in all; $(du -sxh "$work" | cut -f1) under $work"
