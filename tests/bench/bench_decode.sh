#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# bench_decode.sh — `make bench`: decode throughput, ours vs libfreenect, same shim, same capture,
# same run; and our per-frame latency from frame ready (last packet handled) to decoded.
set -eu
B=${B:-build}
CAP=$B/test-data/loop-310.pcap
N=${BENCH_FRAMES:-600}   # depth + video frames (the capture holds 310 of each)
SHIM=$PWD/$B/libusb-replay.so
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
v() { sed -n "s/^$1 //p" "$2"; }
echo "decode over build/libusb-replay.so at full speed, $N frames (depth + Bayer), capture $CAP, median of ${BENCH_REPS:-3} runs"
printf "%-6s %-34s %10s %10s %12s\n" mode peer "frames/s" "cpu s" "ratio"
# Each side runs REPS times, interleaved; the run with the median frame rate is reported.
REPS=${BENCH_REPS:-3}
median_run() { # OUT-PREFIX -> copies the median run to OUT-PREFIX
    for i in $(seq 1 "$REPS"); do echo "$(v frames_per_s "$1.$i") $i"; done | sort -n | awk -v m=$(( (REPS + 1) / 2 )) 'NR==m {print $2}'
}
for mode in raw full; do
    for i in $(seq 1 "$REPS"); do
        $B/bench/bench_decode "$CAP" "$N" $mode >"$T/ours.$i" 2>"$T/ours.err" || { cat "$T/ours.err"; exit 1; }
        AVATARBOX_REPLAY=$PWD/$CAP AVATARBOX_REPLAY_SPEED=0 LD_PRELOAD=$SHIM $B/bench/bench_fn "$N" $mode >"$T/fn.$i" 2>"$T/fn.err" || { cat "$T/fn.err"; exit 1; }
    done
    cp "$T/ours.$(median_run "$T/ours")" "$T/ours"; cp "$T/fn.$(median_run "$T/fn")" "$T/fn"
    o=$(v frames_per_s "$T/ours"); f=$(v frames_per_s "$T/fn")
    oc=$(v cpu_s "$T/ours"); fc=$(v cpu_s "$T/fn")
    what_o="avatarbox"; what_f="libfreenect 0.5.3"
    [ $mode = raw ] && { what_o="$what_o (11-bit -> u16, Bayer)"; what_f="$what_f (DEPTH_11BIT, BAYER)"; }
    [ $mode = full ] && { what_o="$what_o (registered, RGB, 2 greys)"; what_f="$what_f (REGISTERED, RGB)"; }
    printf "%-6s %-34s %10s %10s %12s\n" $mode "$what_o" "$o" "$oc" "$(echo "$o $f" | awk '{printf "%.2fx", $1/$2}')"
    printf "%-6s %-34s %10s %10s\n" "" "$what_f" "$f" "$fc"
    echo "       our latency frame ready -> decoded: mean $(v latency_mean_us "$T/ours") us, p99 $(v latency_p99_us "$T/ours") us, max $(v latency_max_us "$T/ours") us; kernels $(v kernels "$T/ours")"
    echo "       frames per CPU second (less sensitive to a shared host): ours $(echo "$(v frames "$T/ours") $oc" | awk '{printf "%.0f", $1/$2}'), peer $(echo "$(v frames "$T/fn") $fc" | awk '{printf "%.0f", $1/$2}'), $(echo "$(v frames "$T/ours") $oc $(v frames "$T/fn") $fc" | awk '{printf "%.2fx", ($1/$2)/($3/$4)}')"
done
