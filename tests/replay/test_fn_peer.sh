#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_fn_peer.sh — Debian's libfreenect 0.5.3 (through tests/replay/fn_peer) driven by
# build/libusb-replay.so on captures made by `avatarbox synth`; the frames fn_peer writes are
# compared with the frames the capture was made from (tests/replay/rp_tool check).
# Prints one ok/not ok/skip line per case (tests/run.sh counts them).
B=${B:-build}
T=$B/tests/replay-sh.$$   # per run: several runs of the suite may share the build tree
SHIM=$B/libusb-replay.so
PEER=$B/tests/replay/fn_peer
TOOL=$B/tests/replay/rp_tool
rm -rf "$T"; mkdir -p "$T"
trap '[ -n "${KEEP:-}" ] || rm -rf "$T"' EXIT

ok() { echo "ok - $1"; }
nok() { echo "not ok - $1"; [ -n "${2:-}" ] && [ -f "$2" ] && sed 's/^/#   /' "$2" | tail -15; }
# peer NAME CAPTURE [env...] -- fn_peer args: runs fn_peer under the shim, output in $T/NAME
peer() {
    name=$1; capf=$2; shift 2
    envs=""
    while [ "$1" != "--" ]; do envs="$envs $1"; shift; done
    shift
    env AVATARBOX_REPLAY="$capf" AVATARBOX_REPLAY_SPEED=0 AVATARBOX_REPLAY_STATS="$T/$name.stats" $envs \
        LD_PRELOAD="$SHIM" "$PEER" "$@" "$T/$name" >"$T/$name.stdout" 2>"$T/$name.stderr"
    echo $? >"$T/$name.rc"
}
rc() { cat "$T/$1.rc"; }
stat() { awk -v k="$2" '$1 == k { print $2 }' "$T/$1.stats"; }
check() { # check NAME DSPEC BSPEC N [vmode] [dmode]
    name=$1; shift
    "$TOOL" check "$T/$name" "$@" >"$T/$name.check" 2>&1
}

for f in "$SHIM" "$PEER" "$TOOL" "$B/avatarbox"; do
    if [ ! -x "$f" ] && [ ! -f "$f" ]; then echo "not ok - setup: $f missing (make tests-build)"; exit 1; fi
done
if ! "$TOOL" frames "$T/in" 6 || ! "$B/avatarbox" synth "$T/s.pcap" --depth "$T/in/d" --bayer "$T/in/b" --frames 6 \
        >"$T/synth.log" 2>&1; then
    nok "synth capture" "$T/synth.log"; exit 1
fi
D="$T/in/d"; V="$T/in/b"

# ABI: every libusb function libfreenect 0.5.3 (and the real libusb) has is defined; nothing else leaks
if command -v nm >/dev/null; then
    nm -D --defined-only "$SHIM" | awk '{print $3}' | sort >"$T/ours.txt"
    missing=""
    for lib in /usr/lib/x86_64-linux-gnu/libfreenect.so.0.5.3 /lib/x86_64-linux-gnu/libusb-1.0.so.0 "$B/avatarbox"; do
        [ -f "$lib" ] || continue
        { nm -D --undefined-only "$lib"; nm -D --defined-only "$lib"; } | awk '$NF ~ /^libusb_/ {print $NF}' | sort -u >"$T/want.txt"
        [ "$lib" = /usr/lib/x86_64-linux-gnu/libfreenect.so.0.5.3 ] && n_lf=$(wc -l <"$T/want.txt")
        missing="$missing$(comm -23 "$T/want.txt" "$T/ours.txt" | tr '\n' ' ')"
    done
    extra=$(grep -v '^libusb_' "$T/ours.txt" | tr '\n' ' ')
    if [ -z "$missing" ] && [ -z "$extra" ] && [ "${n_lf:-30}" -ge 30 ]; then
        ok "exports: $(wc -l <"$T/ours.txt") libusb_* functions, the ${n_lf:-?} libfreenect and build/avatarbox imports among them, nothing else"
    else nok "exports (missing: $missing; extra: $extra)"; fi
else
    echo "skip - exports: nm not installed"
fi

peer bayer "$T/s.pcap" -- -n 4 -d 11bit -v bayer
if [ "$(rc bayer)" = 0 ] && check bayer "$D" "$V" 4 bayer 11bit; then ok "libfreenect 11-bit depth + Bayer frames equal the capture's"
else nok "libfreenect 11-bit depth + Bayer frames equal the capture's" "$T/bayer.check"; cat "$T/bayer.stderr" | sed 's/^/#   /' | tail -5; fi
if [ ! -s "$T/bayer.stdout" ]; then ok "no stdout noise"; else nok "no stdout noise" "$T/bayer.stdout"; fi
if [ "$(stat bayer gm_unmatched)" = 0 ] && [ "$(stat bayer gm_matched)" -ge 16 ]; then ok "every camera command answered from the capture"
else nok "every camera command answered from the capture" "$T/bayer.stats"; fi

peer rgb "$T/s.pcap" -- -n 3 -d 11bit -v rgb
if [ "$(rc rgb)" = 0 ] && check rgb "$D" "$V" 3 rgb 11bit; then ok "RGB keeps the recorded Bayer sites"
else nok "RGB keeps the recorded Bayer sites" "$T/rgb.check"; fi

peer mm "$T/s.pcap" -- -n 2 -d mm -v none
if [ "$(rc mm)" = 0 ] && check mm "$D" "$V" 2 bayer mm >/dev/null; grep -q '^ok - depth mm present' "$T/mm.check" && \
   grep -q '^ok - depth mm range' "$T/mm.check"; then ok "depth in mm (registration data from the capture)"
else nok "depth in mm (registration data from the capture)" "$T/mm.check"; fi

peer reg "$T/s.pcap" -- -n 2 -d registered -v none
if [ "$(rc reg)" = 0 ] && [ "$(grep -c '^d-' "$T/reg/INDEX.txt")" = 2 ]; then ok "registered depth streams"
else nok "registered depth streams" "$T/reg.stderr"; fi

peer serial "$T/s.pcap" -- -s A00366A08792039A -n 1 -v none
peer noserial "$T/s.pcap" -- -s NOSUCHSERIAL0000 -n 1 -v none
if [ "$(rc serial)" = 0 ] && [ "$(rc noserial)" = 1 ]; then ok "open by camera serial"
else nok "open by camera serial (rc $(rc serial) / $(rc noserial))" "$T/serial.stderr"; fi

peer motor "$T/s.pcap" -- -m -n 1 -v none
a=$(grep '^a-' "$T/motor/INDEX.txt" 2>/dev/null | head -1)
if [ "$(rc motor)" = 0 ] && [ -n "$a" ] && [ "$(od -An -t d2 -j 2 -N 2 "$T/motor/$a" | tr -d ' ')" = 819 ]; then
    ok "motor opened, tilt state answered (accel y = 819 counts)"
else nok "motor opened, tilt state answered" "$T/motor.stderr"; fi

# models 1473 and K4W: no motor device; libfreenect's keep-alive and motor go to the audio device
for m in 1473 k4w; do
    "$B/avatarbox" synth "$T/$m.pcap" --depth "$D" --bayer "$V" --frames 3 --model $m >"$T/synth-$m.log" 2>&1
    peer m$m "$T/$m.pcap" -- -m -n 2 -t 2 -d 11bit -v bayer
    a=$(grep '^a-' "$T/m$m/INDEX.txt" 2>/dev/null | head -1)
    if [ "$(rc m$m)" = 0 ] && check m$m "$D" "$V" 2 bayer 11bit && [ -n "$a" ] && \
       [ "$(od -An -t d2 -j 2 -N 2 "$T/m$m/$a" | tr -d ' ')" = 819 ]; then
        ok "model $m: frames, and the motor state over the audio device's bulk protocol"
    else nok "model $m (rc $(rc m$m))" "$T/m$m.check"; sed 's/^/#   /' "$T/m$m.stderr" | tail -3; fi
done

# two Kinects enumerated (only the first one streams): libfreenect opens either
"$B/avatarbox" synth "$T/k2.pcap" --depth "$D" --bayer "$V" --frames 3 --kinects 2 >"$T/synth-k2.log" 2>&1
peer k2a "$T/k2.pcap" -- -m -i 0 -n 2 -t 2
peer k2b "$T/k2.pcap" -- -m -s A00366A087920391 -n 1 -t 1
if [ "$(rc k2a)" = 0 ] && check k2a "$D" "$V" 2 bayer 11bit && [ "$(rc k2b)" = 3 ]; then
    ok "two Kinects: the first streams, the second opens by serial (no frames recorded: timeout)"
else nok "two Kinects (rc $(rc k2a) / $(rc k2b))" "$T/k2b.stderr"; fi

# libfreenect_sync: its own event thread, motor/LED control from the caller's thread (paced replay)
env AVATARBOX_REPLAY="$T/s.pcap" AVATARBOX_REPLAY_STATS="$T/sync.stats" LD_PRELOAD="$SHIM" \
    "$B/tests/replay/fn_sync_peer" 3 >"$T/sync.stdout" 2>"$T/sync.stderr"
if [ $? = 0 ]; then ok "libfreenect_sync: frames in order while another thread drives the motor ($(cat "$T/sync.stdout"))"
else nok "libfreenect_sync ($(cat "$T/sync.stdout"))" "$T/sync.stderr"; fi

# paced replay gives the same frames as SPEED=0 (the pace itself is not asserted)
start=$(date +%s%N)
peer paced "$T/s.pcap" AVATARBOX_REPLAY_SPEED=1 -- -n 3 -d 11bit -v bayer
end=$(date +%s%N)
if [ "$(rc paced)" = 0 ] && check paced "$D" "$V" 3 bayer 11bit; then
    ok "paced replay (SPEED=1) gives the same frames"
    echo "# paced: 3 depth + 3 video frames in $(( (end - start) / 1000000 )) ms (recorded: 3 frames = 100 ms)"
else nok "paced replay (SPEED=1) gives the same frames" "$T/paced.check"; fi

# end of capture: 6 frames recorded, 10 asked
peer short "$T/s.pcap" -- -n 10 -t 1 -v none
peer looped "$T/s.pcap" AVATARBOX_REPLAY_LOOP=1 -- -n 10 -t 2 -v none
if [ "$(rc short)" = 3 ] && [ "$(grep -c '^d-' "$T/short/INDEX.txt")" -ge 5 ] && [ "$(stat short end_of_capture)" = 1 ]; then
    ok "end of capture: no more frames, reported in the stats file"
else nok "end of capture: no more frames (rc $(rc short))" "$T/short.stats"; fi
if [ "$(rc looped)" = 0 ] && [ "$(grep -c '^d-' "$T/looped/INDEX.txt")" = 10 ] && [ "$(stat looped ep82_loops)" -ge 1 ]; then
    ok "AVATARBOX_REPLAY_LOOP=1 loops"
else nok "AVATARBOX_REPLAY_LOOP=1 loops (rc $(rc looped))" "$T/looped.stats"; fi

# device leaves during depth frame 3: libfreenect sees the unplug and process_events fails
"$B/avatarbox" synth "$T/unplug.pcap" --depth "$D" --bayer "$V" --frames 6 --unplug 3 >"$T/synth-u.log" 2>&1
peer unplug "$T/unplug.pcap" -- -n 6 -t 2 -v bayer
nd=$(grep -c '^d-' "$T/unplug/INDEX.txt" 2>/dev/null)
if [ "$(rc unplug)" = 4 ] && [ "$nd" = 3 ] && [ "$(stat unplug device_gone)" = 1 ]; then
    ok "device leaving: libfreenect reports it after 3 frames"
else nok "device leaving (rc $(rc unplug), $nd depth frames)" "$T/unplug.stderr"; fi

# depth endpoint stalls for 8 transfers during frame 1: libfreenect resubmits and keeps streaming
"$B/avatarbox" synth "$T/stall.pcap" --depth "$D" --bayer "$V" --frames 6 --stall 1 >"$T/synth-s.log" 2>&1
peer stall "$T/stall.pcap" -- -n 4 -t 2 -v none
if [ "$(rc stall)" = 0 ] && [ "$(stat stall stalls)" = 8 ] && [ "$(grep -c '^d-' "$T/stall/INDEX.txt")" = 4 ]; then
    ok "stalled transfers reach libfreenect as LIBUSB_TRANSFER_STALL, streaming continues"
else nok "stall (rc $(rc stall), stalls $(stat stall stalls))" "$T/stall.stats"; fi

env AVATARBOX_REPLAY="$T/none.pcap" LD_PRELOAD="$SHIM" "$PEER" -n 1 "$T/missing" >"$T/missing.stdout" 2>"$T/missing.stderr"
if [ $? = 1 ] && grep -q "$T/none.pcap" "$T/missing.stderr"; then ok "missing capture: clear message naming the file"
else nok "missing capture: clear message naming the file" "$T/missing.stderr"; fi

# real frames (shared data, optional)
W=${AVATARBOX_SHARED_DATA:-../shared/data}/kinect/webnect
if [ -f "$W/depth.11bit.raw" ] && [ -f "$W/bayer.raw" ]; then
    "$B/avatarbox" synth "$T/real.pcap" --depth "$W/depth.11bit.raw" --bayer "$W/bayer.raw" --frames 2 >"$T/synth-r.log" 2>&1
    peer real "$T/real.pcap" -- -n 2 -d 11bit -v bayer
    if [ "$(rc real)" = 0 ] && check real "$W/depth.11bit.raw" "$W/bayer.raw" 2 bayer 11bit; then
        ok "real webnect frames through libfreenect, bit-exact"
    else nok "real webnect frames through libfreenect" "$T/real.check"; fi
else
    echo "skip - real webnect frames: ../shared/data/kinect/webnect absent"
fi
exit 0
