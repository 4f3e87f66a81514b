#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# bench_out_stall.sh — a display controller that stops reading for 10 s: the loop's frame rate and
# latency before, during and after the stall, against the same run without a serial line. The
# four-person scene with the ARKit weights (405 bytes a frame, 12 KB/s) fills the pty's 64 KB
# buffer within the stall, so the box really meets a full line (its log counts the frames dropped
# while the line was busy). Figures only: timing is never asserted.
set -u
. tests/support/fixture.sh
tfx_begin stall
CAP=$B/test-data/loop4-150.pcap
[ -s "$CAP" ] || { echo "bench_out_stall: $CAP missing (make test builds it)"; exit 0; }
READ_S=6; STALL_S=10; FRAMES=${STALL_FRAMES:-780}
ARGS="--capture $CAP --frames $FRAMES --set faces.max_faces=4 --set serial.arkit=true"

# rate and latency of the stats lines with t in [a, b): "fps latency_us latency_max_us"
window() {
    awk -v a="$2" -v b="$3" '
        /run: t=/ { t = $3; sub(/^t=/, "", t); sub(/s$/, "", t); t += 0
                    if (t < a || t >= b) next
                    for (i = 1; i <= NF; i++) {
                        if ($i == "video" && $(i + 2) ~ /\/s\)/) { r = $(i + 2); gsub(/[()\/s]/, "", r); fps += r; nf++ }
                        if ($i == "video" && $(i + 2) == "(max") { lat += $(i + 1); nl++ }
                    } }
        END { printf "%5.1f fps  %6.0f us", nf ? fps / nf : 0, nl ? lat / nl : 0 }' "$1"
}

export AVATARBOX_REPLAY_LOOP=1
$AB run $ARGS >"$T/base.log" 2>&1
$B/bench/stall_reader "$T/pty" $READ_S $STALL_S >"$T/reader.out" 2>&1 &
RD=$!; PIDS="$PIDS $RD"
i=0; while [ ! -s "$T/pty" ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
$AB run $ARGS --serial "$(cat "$T/pty")" >"$T/stall.log" 2>&1
wait $RD
s0=$READ_S; s1=$((READ_S + STALL_S)); end=$((s1 + 8))
echo "loop (four faces, ARKit on the line), video frames per second and mean latency ready -> decoded:"
printf "  %-34s %-24s %-24s %-24s\n" "" "t 1..${s0} s" "t ${s0}..${s1} s (stalled)" "t ${s1}..${end} s"
printf "  %-34s %-24s %-24s %-24s\n" "no serial line" "$(window "$T/base.log" 1 $s0)" "$(window "$T/base.log" $s0 $s1)" "$(window "$T/base.log" $s1 $end)"
printf "  %-34s %-24s %-24s %-24s\n" "display stops reading for ${STALL_S} s" "$(window "$T/stall.log" 1 $s0)" "$(window "$T/stall.log" $s0 $s1)" "$(window "$T/stall.log" $s1 $end)"
grep 'faces frames and' "$T/stall.log" | sed 's/^I out: /  box: /'
grep 'results taken' "$T/stall.log" | sed 's/^I out: /  box: /'
sed 's/^/  /' "$T/reader.out"
