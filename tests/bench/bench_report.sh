#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# bench_report.sh — `make bench` writes docs/performance.md: the loop's CPU per frame per stage and
# whole (1 face: build/default-capture.pcap, 4 faces: build/test-data/loop4-150.pcap), CPU % of one
# core at 30 fps, RSS, start-up, latency from the last USB packet of a frame to its result, each
# beside its peer measured in the same run (libfreenect decoding over the same shim; dlib's
# landmarks, -O3 -DNDEBUG, on the same boxes; OpenCV's detector on the same images) and the goal.
# The machine's load average is recorded at the start and the end: figures from a loaded machine
# are slower, the ratios ours/peer of one run are what compares. Re-runnable: `make bench`, or
# `tests/bench/bench_report.sh` after `make bench` built the tools. OUT=path writes elsewhere.
set -eu
B=${B:-build}
OUT=${OUT:-docs/performance.md}
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
v() { sed -n "s/^$1 //p" "$2" | head -1; }
load() { cut -d' ' -f1-3 /proc/loadavg; }
calc() { awk "BEGIN { printf \"$1\", $2 }"; }

LOAD0=$(load)
START=$(date -u +%Y-%m-%dT%H:%MZ)
echo "bench_report: load average $LOAD0; the loop at the recorded pace (about 5 s per capture, 3 runs each)"

# ---- the loop, 1 and 4 faces: median run (by processing CPU per frame) of REPS ----
REPS=${BENCH_REPS:-3}
loop_runs() { # NAME CAPTURE FRAMES
    for i in $(seq 1 "$REPS"); do
        "$B/bench/bench_loop" "$2" "$3" 30 >"$T/$1.$i" 2>"$T/$1.err.$i" || { cat "$T/$1.err.$i"; exit 1; }
        echo "$(v processing_us_per_frame "$T/$1.$i") $i"
    done | sort -n | awk -v m=$(( (REPS + 1) / 2 )) 'NR == m { print $2 }' >"$T/$1.median"
    cp "$T/$1.$(cat "$T/$1.median")" "$T/$1"
}
loop_runs one "$B/default-capture.pcap" 150
loop_runs four "$B/test-data/loop4-150.pcap" 140

# ---- avatarbox run itself: peak RSS and start-up to the first frame (run --frames 1) ----
/usr/bin/time -f "%M %e" -o "$T/rss_full" "$B/avatarbox" run --set run.stats_interval_ms=0 >/dev/null 2>&1 || true
# start-up: 5 runs of --frames 1 of BIN, the median whole command ($T/TAG_one: "rss_kB s") and the
# median "start-up:" line ($T/TAG_startup: the command's start to the first processed frame, then
# where the time went); one run alone moves by 2x on a shared machine
start5() { # BIN TAG
    for i in 1 2 3 4 5; do
        /usr/bin/time -f "%M %e" -o "$T/$2_one.$i" "$1" run --frames 1 --set run.stats_interval_ms=0 >/dev/null 2>"$T/$2_log.$i" || true
        cat "$T/$2_one.$i"
    done | sort -n -k2 | sed -n 3p >"$T/$2_one"
    for i in 1 2 3 4 5; do
        sed -n 's/.*start-up: first frame processed \([0-9.]*\) ms after the command started (\(.*\))$/\1 \2/p' "$T/$2_log.$i"
    done | sort -n | sed -n 3p >"$T/$2_startup"
}
start5 "$B/avatarbox" host
RUN_RSS_MB=$(awk '{ printf "%.0f", $1 / 1024 }' "$T/rss_full")
RUN1_S=$(awk '{ print $2 }' "$T/host_one")
STARTUP_MS=$(cut -d' ' -f1 "$T/host_startup"); STARTUP_PARTS=$(cut -d' ' -f2- "$T/host_startup")
# the kiosk binary (make BOARD=host-kiosk: libc and libusb only), when it was built
KIOSK=$B/host-kiosk/avatarbox
if [ -x "$KIOSK" ]; then
    export AVATARBOX_REPLAY_LIB="$PWD/$B/libusb-replay.so"
    /usr/bin/time -f "%M %e" -o "$T/krss_full" "$KIOSK" run --set run.stats_interval_ms=0 >/dev/null 2>&1 || true
    start5 "$KIOSK" kiosk
    K_RSS="$(awk '{ printf "%.0f", $1 / 1024 }' "$T/krss_full") MB"
    K_RUN1="$(awk '{ printf "%.0f", $2 * 1000 }' "$T/kiosk_one") ms, median of 5"
    K_STARTUP="$(cut -d' ' -f1 "$T/kiosk_startup") ms"
else
    K_RSS="not built (make BOARD=host-kiosk)"; K_RUN1=$K_RSS; K_STARTUP=$K_RSS
fi

# ---- peers ----
echo "bench_report: decode vs libfreenect (bench_decode.sh)"
BENCH_REPS=${BENCH_REPS:-3} sh tests/bench/bench_decode.sh >"$T/decode" 2>&1 || echo "(bench_decode.sh failed)" >>"$T/decode"
dec() { # MODE -> "ours_fps peer_fps ratio ours_cpu peer_cpu"
    awk -v m="$1" '$1 == m { o = $(NF-2); oc = $(NF-1); r = $NF; getline; print o, $(NF-1), r, oc, $NF }' "$T/decode"
}
deccpu() { # MODE -> "ours peer ratio" in frames per CPU second
    awk -v m="$1" '$1 == m { f = 1 } f && /frames per CPU second/ { gsub(",", ""); print $(NF-3), $(NF-1), $NF; exit }' "$T/decode"
}
echo "bench_report: landmarks vs dlib (bench_landmarks)"
"$B/bench/bench_landmarks" >"$T/lm" 2>&1 || true
lmrow() { awk -v k="$1" 'index($0, k) == 3 { print $3, $4 }' "$T/lm" | head -1; }
echo "bench_report: per-frame decode (bench_kinect)"
"$B/bench/bench_kinect" >"$T/kin" 2>&1 || true
echo "bench_report: detection vs OpenCV (bench_detect)"
"$B/bench/bench_detect" >"$T/det" 2>&1 || true
LOAD1=$(load)

# ---- the page ----
o() { v "$1" "$T/one"; }
f() { v "$1" "$T/four"; }
cpu_pct() { calc "%.1f" "$1 / 33333.3 * 100"; }
ms() { calc "%.2f" "$1 / 1000"; }
LM_OURS=$(lmrow "ours fixed"); LM_DLIB=$(lmrow "dlib 19.24")
LM_PASS=${LM_OURS%% *}; LM_DLIB_PASS=${LM_DLIB%% *}
LM_COLD=$(sed -n 's/.*cold caches before each fit.*median \([0-9.]*\) us.*/\1/p' "$T/lm")
LM_IDLE=$(sed -n 's/.*30 ms asleep before each fit.*median \([0-9.]*\) us.*/\1/p' "$T/lm")
RAW=$(dec raw); FULL=$(dec full)
{
cat <<EOF
# Performance

Written by \`make bench\` (tests/bench/bench_report.sh); every figure below comes from one run of it,
the peers measured in the same run. Re-run: \`make bench\` (about 5 minutes).

Run: $START, commit $(git rev-parse --short HEAD 2>/dev/null || echo "?"), $(nproc) cores ($(sed -n 's/^model name[^:]*: //p' /proc/cpuinfo | head -1)),
load average $LOAD0 at the start and $LOAD1 at the end (the machine is shared: absolute figures
rise with the load, ratios of one run hold better). Decoders: $(sed -n 's/^preprocess depth per frame (\([a-z0-9.]*\)).*/\1/p' "$T/kin").

## The loop (\`bench_loop\`: replay at the recorded 30 + 30 frames/s, the processing thread's CPU per stage)

Median of $REPS runs; the first 30 frames (start, first detection) are not counted.

| stage, CPU per video frame | 1 face (default capture) | 4 faces (loop4-150) | goal |
|---|---|---|---|
| preprocess depth (one pass: unpack, mm, registration), per depth frame | $(ms "$(o pre_depth_us_per_frame)") ms | $(ms "$(f pre_depth_us_per_frame)") ms | |
| preprocess video (demosaic -> two greys) | $(ms "$(o pre_video_us_per_frame)") ms | $(ms "$(f pre_video_us_per_frame)") ms | |
| face stages (track, landmarks, detect, pose) | $(ms "$(o faces_us_per_frame)") ms | $(ms "$(f faces_us_per_frame)") ms | |
| of which landmarks ($(o fits_per_frame) / $(f fits_per_frame) fits per frame) | $(ms "$(o landmarks_us_per_frame)") ms | $(ms "$(f landmarks_us_per_frame)") ms | |
| of which pose | $(ms "$(o pose_us_per_frame)") ms | $(ms "$(f pose_us_per_frame)") ms | |
| of which detection + tracking (the rest) | $(calc "%.2f" "($(o faces_us_per_frame) - $(o landmarks_us_per_frame) - $(o pose_us_per_frame)) / 1000") ms | $(calc "%.2f" "($(f faces_us_per_frame) - $(f landmarks_us_per_frame) - $(f pose_us_per_frame)) / 1000") ms | |
| blend (avatar meshes) | $(ms "$(o blend_us_per_frame)") ms | $(ms "$(f blend_us_per_frame)") ms | |
| **processing thread, whole** | **$(ms "$(o processing_us_per_frame)") ms** | **$(ms "$(f processing_us_per_frame)") ms** | 2 ms / 5 ms |
| process (event thread and replay shim included) | $(ms "$(o process_us_per_frame)") ms | $(ms "$(f process_us_per_frame)") ms | |
| CPU % of one core at 30 fps (processing thread) | $(cpu_pct "$(o processing_us_per_frame)") % | $(cpu_pct "$(f processing_us_per_frame)") % | 6 % (1 face) |
| CPU % of one core at 30 fps (process) | $(cpu_pct "$(o process_us_per_frame)") % | $(cpu_pct "$(f process_us_per_frame)") % | 10 % |
| latency last USB packet of a video frame -> result published, p50 / p99 / max | $(ms "$(o latency_p50_us)") / $(ms "$(o latency_p99_us)") / $(ms "$(o latency_max_us)") ms | $(ms "$(f latency_p50_us)") / $(ms "$(f latency_p99_us)") / $(ms "$(f latency_max_us)") ms | |
| processing thread wake-ups | $(o waits_per_s) /s | $(f waits_per_s) /s | one per frame (60 /s) |

A landmark fit in the loop: $(o lm_us_per_fit) us (1 face), $(f lm_us_per_fit) us (4 faces); out of the loop
(\`bench_landmarks\`, same run): $LM_PASS us per face ("pass": all 48 test faces in turn) — peer
below.

## Memory and start-up

| | ours | goal |
|---|---|---|
| peak RSS of \`avatarbox run\` (default capture, to the end) | $RUN_RSS_MB MB | 64 MB |
| peak RSS of \`bench_loop\` (the loop in one process, no re-exec, no OpenCV) | $(calc "%.0f" "$(o rss_kb) / 1024") MB | |
| \`avatarbox run --frames 1\` whole command (start, re-exec under the shim, models, first frame, exit), median of 5 | $(calc "%.0f" "$RUN1_S * 1000") ms | |
| \`avatarbox run\` start -> first frame processed (its \`start-up:\` line, median of 5) | ${STARTUP_MS:-?} ms | 150 ms |
| peak RSS of the kiosk binary \`$B/host-kiosk/avatarbox run\` (default capture, to the end) | $K_RSS | 64 MB |
| kiosk binary \`run --frames 1\` whole command | $K_RUN1 | |
| kiosk binary start -> first frame processed (its \`start-up:\` line, median of 5) | $K_STARTUP | 150 ms |
| bench_loop: process start -> first result published (includes the replay's first frame at 30 fps) | $(o first_result_ms) ms | |

Where the start-up went (the median run's \`start-up:\` line): ${STARTUP_PARTS:-?} (ms).

The arena is sized from the settings and the stages (\`arena: ... MiB mapped\` at start: about
50 MiB, of which 33.5 MB are the landmark model); only what is carved is resident (the sizing
slack is never touched). The replay shim reads the capture through windows (the index through a
4 KiB read buffer, each streaming endpoint through a 256 KiB read window), not a whole-file mapping,
and OpenCV is a plugin loaded only by the commands that decode files (\`run\` never loads it), so
the rest of the RSS is the shim's index and windows and the libraries. "Whole command" times
include the exit; the start-up line ends at the first processed frame (at the recorded pace, the
replay's first complete frame arrives some 30-60 ms after the streams start).

## Peers, same run

| what | ours | peer | ratio | goal |
|---|---|---|---|---|
| decode "raw" over the shim, frames/s (11-bit -> u16, Bayer) | $(echo "$RAW" | cut -d' ' -f1) | $(echo "$RAW" | cut -d' ' -f2) (libfreenect 0.5.3) | $(echo "$RAW" | cut -d' ' -f3) | 2x |
| decode "full" over the shim, frames/s (registered mm, RGB; ours also both greys) | $(echo "$FULL" | cut -d' ' -f1) | $(echo "$FULL" | cut -d' ' -f2) (libfreenect 0.5.3) | $(echo "$FULL" | cut -d' ' -f3) | 2x |
| decode "raw", frames per CPU second of the process (the same runs) | $(deccpu raw | cut -d' ' -f1) | $(deccpu raw | cut -d' ' -f2) (libfreenect 0.5.3) | $(deccpu raw | cut -d' ' -f3) | |
| decode "full", frames per CPU second of the process (the same runs) | $(deccpu full | cut -d' ' -f1) | $(deccpu full | cut -d' ' -f2) (libfreenect 0.5.3) | $(deccpu full | cut -d' ' -f3) | |
| landmarks per face, us ("pass") | $LM_PASS | $LM_DLIB_PASS (dlib 19.24, -O3 -DNDEBUG, lm_oracle) | $(calc "%.1fx" "$LM_DLIB_PASS / $LM_PASS") | 6x |
| landmarks per face, us, caches evicted before each fit (bench_landmarks "cold") | ${LM_COLD:-?} | $LM_DLIB_PASS ("pass", not evicted) | $(calc "%.1fx" "$LM_DLIB_PASS / ${LM_COLD:-1}") | |
| landmarks per face, us, evicted and 30 ms asleep before each fit (bench_landmarks, as the loop's thread between frames) | ${LM_IDLE:-?} | $LM_DLIB_PASS ("pass", not evicted) | $(calc "%.1fx" "$LM_DLIB_PASS / ${LM_IDLE:-1}") | |
| landmarks per face in the loop, us (1 face; cold caches, as above) | $(o lm_us_per_fit) | $LM_DLIB_PASS ("pass", not evicted) | $(calc "%.1fx" "$LM_DLIB_PASS / $(o lm_us_per_fit)") | 6x |

dlib is timed by \`lm_oracle\` (a separate process, the same grey bytes and boxes); its "pass" is
the figure to compare with ours in the loop only as a lower bound for dlib: in the loop its 65 MB of
float leaves would meet the same cold caches as our 33 MB.

Decode figures are whole-process throughput with the shim at full speed (\`bench_decode.sh\`, median
of 3): the shim's own packet delivery is part of both sides.

Per-frame decode work (\`bench_kinect\`, best of 30, the step-by-step reference that preprocess ran
before against the one-pass decoders it runs now):

\`\`\`
$(grep '^preprocess ' "$T/kin")
\`\`\`

Landmarks (\`bench_landmarks\`):

\`\`\`
$(sed -n '/^landmarks per face/,$p' "$T/lm")
\`\`\`

Detection (\`bench_detect\`, ours against OpenCV's cascade on the same images; on the Kinect scenes
the depth proposals that the loop runs beside the full-frame search they replace):

\`\`\`
$(grep -v '^[IWE] ' "$T/det")
\`\`\`

Decode against libfreenect (\`bench_decode.sh\`):

\`\`\`
$(cat "$T/decode")
\`\`\`
EOF
} >"$T/out"
# The soak's section (make soak, tests/soak/soak_report.sh) is kept as it was.
if [ -f "$OUT" ]; then sed -n '/^<!-- soak:begin -->$/,/^<!-- soak:end -->$/p' "$OUT" >"$T/soak"; fi
if [ -s "$T/soak" ]; then { echo; cat "$T/soak"; } >>"$T/out"; fi
cp "$T/out" "$OUT"
echo "bench_report: wrote $OUT (load average $LOAD0 -> $LOAD1)"
