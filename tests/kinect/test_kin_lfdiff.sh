#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_kin_lfdiff.sh — our driver vs Debian's libfreenect 0.5.3 on the same capture, both over
# build/libusb-replay.so: FREENECT_DEPTH_11BIT / _MM / _REGISTERED frames (tests/replay/fn_peer)
# against kin_dump's raw / kin_depth_to_mm / kin_depth_register, byte for byte. Inputs: the real
# webnect depth frame (when ../shared/data is there) and rp_tool's synthetic frames.
B=${B:-build}
T=$B/tests/kin-lfdiff.$$
SHIM=$B/libusb-replay.so
PEER=$B/tests/replay/fn_peer
TOOL=$B/tests/replay/rp_tool
DUMP=$B/tests/kinect/kin_dump
rm -rf "$T"; mkdir -p "$T"
trap '[ -n "${KEEP:-}" ] || rm -rf "$T"' EXIT
for f in "$SHIM" "$PEER" "$TOOL" "$DUMP" "$B/avatarbox"; do
    if [ ! -f "$f" ]; then echo "skip - lfdiff: $f not built"; exit 0; fi
done
"$TOOL" frames "$T/in" 3 >/dev/null 2>&1 || { echo "not ok - lfdiff: rp_tool frames"; exit 1; }
DATA=${AVATARBOX_SHARED_DATA:-../shared/data}
W=$DATA/kinect/webnect
if [ -f "$W/depth.11bit.raw" ] && [ -f "$W/bayer.raw" ]; then
    DEPTHS="$W/depth.11bit.raw,$(ls "$T"/in/d/* | tr '\n' ',' | sed 's/,$//')"
    BAYERS="$W/bayer.raw,$(ls "$T"/in/b/* | tr '\n' ',' | sed 's/,$//')"
    NOTE="real webnect frame + 3 synthetic"
else
    DEPTHS=$(ls "$T"/in/d/* | tr '\n' ',' | sed 's/,$//')
    BAYERS=$(ls "$T"/in/b/* | tr '\n' ',' | sed 's/,$//')
    NOTE="3 synthetic frames (shared data absent)"
fi
if ! "$B/avatarbox" synth "$T/s.pcap" --depth "$DEPTHS" --bayer "$BAYERS" --frames 8 >"$T/synth.log" 2>&1; then
    echo "not ok - lfdiff: synth capture"; sed 's/^/#   /' "$T/synth.log" | tail -5; exit 1
fi
echo "# inputs: $NOTE"
# data part of every d- file, as a sorted set of checksums (frame order may differ by a skipped frame)
sums() { for f in "$1"/$2; do tail -c $3 "$f" | md5sum | cut -d' ' -f1; done | sort -u; }
fail=0
for mode in 11bit mm registered rgb; do
    if [ $mode = rgb ]; then pa="-d none -v rgb"; da="-v rgb"; pat="r-*.ppm"; sz=921600
    else pa="-d $mode -v none"; da="-d $mode"; pat="d-*.pgm"; sz=614400; fi
    env AVATARBOX_REPLAY="$T/s.pcap" AVATARBOX_REPLAY_SPEED=0 LD_PRELOAD="$SHIM" \
        "$PEER" -n 6 $pa "$T/lf-$mode" >"$T/lf-$mode.log" 2>&1
    r1=$?
    env AVATARBOX_REPLAY="$T/s.pcap" AVATARBOX_REPLAY_SPEED=0 LD_PRELOAD="$SHIM" \
        "$DUMP" -n 6 $da "$T/kin-$mode" >"$T/kin-$mode.log" 2>&1
    r2=$?
    if [ $r1 -ne 0 ] || [ $r2 -ne 0 ]; then
        echo "not ok - lfdiff $mode: fn_peer exit $r1, kin_dump exit $r2"
        tail -3 "$T/lf-$mode.log" "$T/kin-$mode.log" | sed 's/^/#   /'; fail=1; continue
    fi
    sums "$T/lf-$mode" "$pat" $sz >"$T/lf-$mode.sums"; sums "$T/kin-$mode" "$pat" $sz >"$T/kin-$mode.sums"
    n=$(wc -l <"$T/kin-$mode.sums")
    if cmp -s "$T/lf-$mode.sums" "$T/kin-$mode.sums" && [ "$n" -ge 3 ]; then
        echo "ok - lfdiff $mode: $n distinct frames identical to libfreenect's"
    else
        echo "not ok - lfdiff $mode: frames differ from libfreenect's ($n distinct)"; fail=1
        if [ -n "${TEST_VERBOSE:-}" ]; then diff "$T/lf-$mode.sums" "$T/kin-$mode.sums" | sed 's/^/#   /'; fi
    fi
done
exit $fail
