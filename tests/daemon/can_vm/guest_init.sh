#!/bin/sh
# PID 1 of the user-mode Linux guest that run_can_vm.sh boots (root = the host's / over hostfs).
# Loads can-raw and vcan (the UML package's modules), creates vcan0 (CAN FD MTU), logs it with
# candump, runs licd replaying the recording onto it, and powers off. Each step leaves a line in
# $canvm_dir/guest.txt; "setup failed" (no SocketCAN in this guest) vs "licd exit N".
# Environment from the UML command line: canvm_dir, canvm_licd.
export PATH=/usr/sbin:/usr/bin:/sbin:/bin
# UML keeps only the x87/SSE state of a process (uml_fpregs_shim.cpp): no AVX in glibc's or
# OpenCV's run-time dispatched functions (licd's own code is baseline x86-64).
export GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX,-AVX2,-AVX512F,-AVX512VL,-AVX512BW,-AVX512DQ,-AVX512CD,-EVEX,-FMA,-BMI2
export OPENCV_CPU_DISABLE=AVX,FP16,AVX2,FMA3  # the AVX ones this OpenCV build dispatches to
dir=$canvm_dir
log=$dir/guest.txt
say() { echo "$*" >>"$log"; }
finish() { sync; poweroff -f; }

say "init started"
mount -t proc proc /proc && mount -t sysfs sys /sys && mount -t tmpfs run /run || { say "setup failed: mount"; finish; }
up_s() { cut -d' ' -f1 /proc/uptime; }
say "init at uptime $(up_s) s"
# modprobe reads <root>/lib/modules/<release>; the package keeps them in /usr/lib/uml/modules.
mkdir -p /run/m/lib/modules && ln -s "/usr/lib/uml/modules/$(uname -r)" /run/m/lib/modules/
for m in can-raw vcan; do
  out=$(modprobe -d /run/m "$m" 2>&1) || { say "setup failed: modprobe $m: $out"; finish; }
done
out=$( (ip link add dev vcan0 type vcan && ip link set vcan0 mtu 72 && ip link set vcan0 up) 2>&1) ||
  { say "setup failed: ip link vcan0: $out"; finish; }
say "vcan0 up at uptime $(up_s) s"

candump -L vcan0 >"$dir/candump.log" 2>"$dir/candump_err.txt" &
candump_pid=$!
sleep 0.2
say "licd start at uptime $(up_s) s"
"$canvm_licd" --config "$dir/licd.yaml" --replay "$dir/rec" --speed 1 --can-out vcan0 \
  --status-socket /run/licd.sock 2>"$dir/licd_err.txt"
rc=$?
sleep 0.2  # candump drains the socket
kill "$candump_pid"
say "licd exit $rc at uptime $(up_s) s"
finish
