#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_aarch64.sh [quick|all] — the pure unit tests cross-built for aarch64 (board rpi4's compiler,
# the host-style test configuration: make BOARD=rpi4 KIOSK= B=build/aarch64) and run under
# qemu-user (qemu-aarch64 -L /usr/aarch64-linux-gnu), plus `readelf -d` of the rpi4 kiosk binary
# (no OpenCV, no libstdc++) and its `version` under qemu. quick (make test): core, watchdog and the
# Kinect packet/frame/unpack tests, well under a minute once built; all (make test-aarch64): also the
# command channel, registration, pose and tracking (on the host build's face mesh), blend evaluation
# and the AU engine's tests when that module exists. Left out: tests that fork and lock or signal
# (test_core_rt, test_core_sig, test_alloc_count), since under qemu-user mlockall of the guest address
# space and the malloc interposer run for minutes, and test_landmarks, whose two-thread case does
# not finish within 10 minutes there (its fixed-vs-float case passes: 0.0055 px, as on x86-64). Without the cross packages it installs
# them as root (src/tools/ensure-deps.sh aarch64) or skips with a message. Prints ok/not ok/skip lines;
# each test's lines are prefixed "aarch64 ".
mode=${1:-${AVB_AARCH64:-quick}}
host=${B:-build}
ab=$host/aarch64
tmp=$(mktemp -d /tmp/avb_a64.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
pass() { echo "ok - $1"; }
fail() { echo "not ok - $1"; shift; for l in "$@"; do echo "#   $l"; done; }
have() {
    command -v aarch64-linux-gnu-gcc >/dev/null 2>&1 && command -v qemu-aarch64 >/dev/null 2>&1 &&
        [ -f /usr/lib/aarch64-linux-gnu/pkgconfig/libusb-1.0.pc ] && [ -d /usr/aarch64-linux-gnu/lib ]
}
if ! have; then
    if [ "$(id -u)" = 0 ]; then src/tools/ensure-deps.sh aarch64 >"$tmp/deps.log" 2>&1; fi
    if ! have; then
        echo "skip - aarch64_tests: no aarch64 cross toolchain, arm64 libusb-1.0 and qemu-user (as root: src/tools/ensure-deps.sh aarch64)"
        exit 0
    fi
fi

quick="test_core_arena test_core_fixed test_core_config test_core_crc32 test_watchdog test_kin_stream test_kin_unpack test_kin_dev"
all="$quick test_kin_cmd test_kin_reg test_pose test_track test_blend_eval"
[ -f tests/au/module.mk ] && all="$all $(sed -n 's/^TESTS *+= *//p' tests/au/module.mk | tr '\n' ' ')"
case "$mode" in quick) list=$quick ;; all) list=$all ;; *) echo "usage: test_aarch64.sh [quick|all]" >&2; exit 2 ;; esac

targets=""; for t in $list; do targets="$targets $ab/tests/$t"; done
# gcc 12's aarch64 vectoriser stops with an internal error on tests/blend/test_blend_eval.c: that
# folder is compiled without it here (the product code keeps -O2 as is).
# tests/pose bakes the build folder of the face mesh in (POSE_BUILD_DIR): the host build's, rebuilt
# each time so an object made with another value is never reused
rm -rf "$ab/obj/tests/pose"
start=$(date +%s)
if env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL -u B nice make --no-print-directory -j2 BOARD=rpi4 KIOSK= B="$ab" \
        HOST_B="$host" "tests_blend_CFLAGS=-Itests -fno-tree-vectorize" "tests_pose_CFLAGS=-DPOSE_BUILD_DIR='\"$host\"'" \
        $targets >"$tmp/build.log" 2>&1; then
    pass "aarch64_tests_build ($(echo $list | wc -w) tests, $(( $(date +%s) - start )) s)"
else
    fail "aarch64_tests_build" "$(grep -E 'error|\*\*\*' "$tmp/build.log" | tail -10)"
    exit 1
fi

total=0
for t in $list; do
    s=$(date +%s)
    timeout 600 qemu-aarch64 -L /usr/aarch64-linux-gnu "$ab/tests/$t" >"$tmp/$t.out" 2>&1
    rc=$?
    sed -n 's/^\(ok\|not ok\|skip\) - /\1 - aarch64 /p' "$tmp/$t.out"
    if [ $rc -ne 0 ] && ! grep -q '^not ok - ' "$tmp/$t.out"; then
        fail "aarch64 $t: exited with status $rc under qemu" "$(tail -5 "$tmp/$t.out")"
    fi
    e=$(( $(date +%s) - s )); total=$((total + e))
    echo "# aarch64 $t: $e s under qemu"
done
echo "# aarch64: $(echo $list | wc -w) test binaries, $total s under qemu"

# the kiosk binary for the Pi: direct libraries, and it runs
rb=$host/rpi4
if env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL -u B nice make --no-print-directory -j2 BOARD=rpi4 HOST_B="$host" B="$rb" \
        "$rb/avatarbox" >"$tmp/rpi4.log" 2>&1; then
    needed=$(aarch64-linux-gnu-readelf -d "$rb/avatarbox" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | tr '\n' ' ')
    if [ -n "$needed" ] && ! echo "$needed" | grep -qi 'opencv\|stdc++'; then pass "aarch64_kiosk_readelf_no_opencv ($needed)"
    else fail "aarch64_kiosk_readelf_no_opencv" "NEEDED: $needed"; fi
    v=$(qemu-aarch64 -L /usr/aarch64-linux-gnu "$rb/avatarbox" version 2>&1)
    if echo "$v" | grep -q '(board rpi4, kiosk build'; then pass "aarch64_kiosk_runs_under_qemu ($(echo "$v" | head -1))"
    else fail "aarch64_kiosk_runs_under_qemu" "$v"; fi
else
    fail "aarch64_kiosk_build" "$(tail -10 "$tmp/rpi4.log")"
fi
exit 0
