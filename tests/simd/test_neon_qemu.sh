#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_neon_qemu.sh — the NEON paths of core/simd.h (the rpi4 build's decoders) compiled for aarch64
# and run under qemu-user: test_kin_decode, bit for bit against the scalar reference. SKIPs without
# gcc-aarch64-linux-gnu or qemu-user (Debian packages of those names).
B=${B:-build}
CC_A64=${CC_A64:-aarch64-linux-gnu-gcc}
QEMU=$(command -v qemu-aarch64 || command -v qemu-aarch64-static)
if ! command -v "$CC_A64" >/dev/null 2>&1 || [ -z "$QEMU" ]; then
    echo "skip - neon_decode_under_qemu: needs $CC_A64 and qemu-aarch64 (gcc-aarch64-linux-gnu, qemu-user)"
    exit 0
fi
out=$B/tests/aarch64
mkdir -p "$out"
# test_kin_decode and what it links: the decoders and reference converters, core, the frame packer
if ! "$CC_A64" -Isrc -Idrivers -Isrc/host -Iboard/linux-pc -D_GNU_SOURCE -std=c11 -O2 -Wall -Wextra -Werror \
        -pthread -static -ffunction-sections -fdata-sections -Wl,--gc-sections -o "$out/test_kin_decode" tests/kinect/test_kin_decode.c drivers/kinect/kin_decode.c \
        drivers/kinect/kin_reg.c drivers/kinect/kin_unpack.c src/core/log.c src/core/arena.c \
        src/host/capture/cap_frames.c src/host/capture/cap_synth_ctl.c -lm 2>"$out/build.log"; then
    cat "$out/build.log"
    echo "not ok - neon_decode_under_qemu: the aarch64 build failed"
    exit 1
fi
"$QEMU" -L /usr/aarch64-linux-gnu "$out/test_kin_decode" >"$out/run.log" 2>&1
rc=$?
sed 's/^/# /' "$out/run.log"
if [ $rc -eq 0 ] && grep -q '^# decoder: neon' "$out/run.log" && ! grep -q '^not ok' "$out/run.log"; then
    echo "ok - neon_decode_under_qemu"
else
    echo "not ok - neon_decode_under_qemu"
    exit 1
fi
