#!/usr/bin/env bash
# tests/vcan/run.sh [SCRIPT]: the CAN tests on a real SocketCAN vcan0.
#
# This machine's kernel has no CAN, so they run in a small QEMU x86-64 VM
# (software emulation, about 10 s to boot): Debian's kernel with the can,
# can-raw, can-dev and vcan modules, a busybox initramfs, gwn (the debug
# build), the vcan test binary (cargo feature vcan-tests), can-utils'
# candump, cansend and cangen, the project's plans/ at /plans and
# docs/can-protocol.md at /docs. Inside, /init brings up vcan0, runs
# tests/vcan/suite.sh, then SCRIPT if one is given (as a busybox sh script,
# in a writable /tmp, with the same PATH), and gives the result to QEMU
# through its exit device. Exits 0 only if the suite and SCRIPT passed.
#
# Nothing is installed into the machine's /boot or kept outside the repo:
# the packages are downloaded with apt-get download and unpacked under
# target/tools/vm; cpio is installed with apt if it is missing. The VM's
# console is saved in $CARGO_TARGET_DIR/vcan/console.log. The whole run is
# bounded by VCAN_TIMEOUT seconds (default 300).
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
target=${CARGO_TARGET_DIR:-$repo/target}
case $target in /*) ;; *) target=$repo/$target ;; esac
tools=$repo/target/tools # tools outlive builds, as in scripts/qemu-setup
vm=$tools/vm
out=$target/vcan
limit=${VCAN_TIMEOUT:-300}

say() { echo "vcan: $*" >&2; }
die() { say "error: $*"; exit 1; }
trap 'die "command failed (line $LINENO): $BASH_COMMAND"' ERR

script=${1:-}
if [ -n "$script" ]; then
  [ -f "$script" ] || die "SCRIPT $script: no such file"
  script=$(cd "$(dirname "$script")" && pwd)/$(basename "$script")
fi
[ $# -le 1 ] || die "usage: tests/vcan/run.sh [SCRIPT]"

qbin=$("$repo/scripts/qemu-setup" | tail -n 1)
mkdir -p "$vm" "$out"
exec 8>"$vm/.lock"
flock 8 || die "cannot lock $vm/.lock"
apt_log=$vm/apt.log
# shellcheck source=../../scripts/lib/apt.sh
. "$repo/scripts/lib/apt.sh"
install_pkgs cpio binutils

# 1. The kernel, busybox and can-utils, downloaded once and unpacked; of the
#    kernel only vmlinuz and the four modules are kept. .complete comes last,
#    so an interrupted run is redone.
if [ ! -f "$vm/.complete" ]; then
  apt_update_once
  kernel=$(apt-cache depends linux-image-amd64 |
    sed -n 's/^ *Depends: \(linux-image-[0-9][^ ]*-amd64\)$/\1/p' | head -n 1)
  [ -n "$kernel" ] || die "apt-cache depends linux-image-amd64 names no kernel"
  download_debs "$vm/debs" "$kernel" busybox-static can-utils
  rm -rf "$vm/pkg" "$vm/boot"
  mkdir -p "$vm/pkg" "$vm/boot/modules"
  for d in "$vm"/debs/*.deb; do
    dpkg -x "$d" "$vm/pkg" || die "dpkg -x $d failed"
  done
  cp "$vm"/pkg/boot/vmlinuz-* "$vm/boot/vmlinuz"
  mods=$(echo "$vm"/pkg/lib/modules/*/kernel)
  for m in net/can/can net/can/can-raw drivers/net/can/dev/can-dev drivers/net/can/vcan; do
    if [ -f "$mods/$m.ko" ]; then
      cp "$mods/$m.ko" "$vm/boot/modules/"
    elif [ -f "$mods/$m.ko.xz" ]; then
      xz -dc "$mods/$m.ko.xz" >"$vm/boot/modules/$(basename "$m").ko"
    else
      die "$kernel has no module $m"
    fi
  done
  mkdir -p "$vm/bin"
  cp "$vm/pkg/bin/busybox" "$vm/bin/"
  for b in candump cansend cangen; do cp "$vm/pkg/usr/bin/$b" "$vm/bin/"; done
  dpkg-deb --show --showformat='${Package} ${Version}' "$vm"/debs/linux-image-*.deb >"$vm/boot/version"
  rm -rf "$vm/pkg"
  touch "$vm/.complete"
fi

# 2. gwn and the vcan tests, from the cargo target dir the tests use.
say "cargo test -p gwn-cli --features vcan-tests --test vcan --no-run"
mapfile -t exes < <(cd "$repo" &&
  cargo test -q -p gwn-cli --features vcan-tests --test vcan --no-run \
    --message-format=json-render-diagnostics |
  python3 -c '
import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable"):
        t = m["target"]
        if t["name"] in ("gwn", "vcan"):
            print(t["name"], m["executable"])
')
gwn_exe="" test_exe=""
for e in "${exes[@]}"; do
  case $e in "gwn "*) gwn_exe=${e#gwn } ;; "vcan "*) test_exe=${e#vcan } ;; esac
done
[ -x "$gwn_exe" ] && [ -x "$test_exe" ] || die "cargo built no gwn or vcan test binary"

# 3. The initramfs: everything at the paths the header gives.
root=$out/root
rm -rf "$root"
mkdir -p "$root"/{bin,dev,proc,sys,tmp,lib/modules,tests,docs}
cp "$vm"/bin/* "$root/bin/"
ln -s busybox "$root/bin/sh"
cp "$vm"/boot/modules/*.ko "$root/lib/modules/"
strip --strip-debug -o "$root/bin/gwn" "$gwn_exe"
strip --strip-debug -o "$root/bin/vcan-tests" "$test_exe"
# The dynamic binaries' libraries, at the paths they are found at here.
for b in "$root"/bin/{gwn,vcan-tests,candump,cansend,cangen}; do
  ldd "$b" | awk '/=> \// { print $3 } /^\t\/[^ ]+ \(/ { print $1 }' || true
done | sort -u | while read -r lib; do
  mkdir -p "$root$(dirname "$lib")"
  cp -L "$lib" "$root$lib"
done
cp -r "$repo/plans" "$root/plans"
cp "$repo/docs/can-protocol.md" "$root/docs/"
cp "$repo/tests/vcan/suite.sh" "$root/tests/suite.sh"
if [ -n "$script" ]; then cp "$script" "$root/tests/script"; fi
cat >"$root/init" <<'EOF'
#!/bin/sh
export PATH=/bin GWN=/bin/gwn GWN_PLANS=/plans GWN_VCAN=vcan0
/bin/busybox --install -s /bin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
mount -t tmpfs tmpfs /tmp
code=0
for m in can can-raw can-dev vcan; do insmod /lib/modules/$m.ko || code=4; done
if [ $code -eq 0 ] && ip link add dev vcan0 type vcan && ip link set up vcan0; then
  echo "vcan: vcan0 is up ($(uname -r))"
  cd /tmp
  sh /tests/suite.sh || code=1
  if [ -f /tests/script ]; then
    echo "vcan: running SCRIPT"
    sh /tests/script || code=$((code | 2))
  fi
else
  echo "vcan: could not bring up vcan0"
  code=4
fi
echo "vcan: guest exit code $code"
# QEMU's isa-debug-exit turns the byte written to port 0xf4 into its own
# exit status (code << 1) | 1.
printf "\\$(printf %03o $code)" | dd of=/dev/port bs=1 seek=244 count=1 2>/dev/null
poweroff -f
EOF
chmod +x "$root/init"
(cd "$root" && find . | cpio -o -H newc --quiet) | gzip -1 >"$out/initrd.gz"

# 4. The VM, bounded. Two virtual CPUs: the controller and the gripper are
#    separate processes with deadlines.
say "booting $(cat "$vm/boot/version") under QEMU (at most ${limit} s)"
start=$SECONDS
rc=0
timeout --foreground -k 5 "$limit" "$qbin/qemu-system-x86_64" -accel tcg -M pc -smp 2 -m 1024 \
  -nographic -no-reboot -nic none -kernel "$vm/boot/vmlinuz" -initrd "$out/initrd.gz" \
  -append "console=ttyS0 panic=-1 quiet" \
  -device isa-debug-exit,iobase=0xf4,iosize=0x04 </dev/null | tee "$out/console.log" ||
  rc=${PIPESTATUS[0]}
say "the VM ran $((SECONDS - start)) s"
case $rc in
  1) say "passed"; exit 0 ;;
  124 | 137) die "the VM did not finish within ${limit} s (console: $out/console.log)" ;;
  0) die "the VM stopped without a result (console: $out/console.log)" ;;
  *)
    if [ $((rc % 2)) -eq 1 ]; then
      code=$(((rc - 1) / 2))
      [ $((code & 1)) -eq 0 ] || say "the suite failed"
      [ $((code & 2)) -eq 0 ] || say "SCRIPT failed"
      [ $((code & 4)) -eq 0 ] || say "vcan0 could not be brought up"
      exit 1
    fi
    die "QEMU failed with status $rc (console: $out/console.log)"
    ;;
esac
