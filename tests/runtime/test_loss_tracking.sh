#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_loss_tracking.sh — damaged frames are useful: the default scene (150 frames a stream) with
# 1 % independent packet loss on both streams, replayed through the shim with the default
# `kinect.damaged_frames = mark`. Nearly every frame loses a packet (242 per depth frame), so
# dropping damaged frames would leave about 1 in 11. Shown: at least 95 % of the frames are
# delivered (processed, or skipped because the loop was behind: the driver delivered them), the
# face is tracked in at least 90 % of the processed video frames, and the face confidence (the
# CSV's confidence column) of the damaged run is below the clean run's, frame by frame, in the
# frames whose landmarks a loss reached (at least 15 % of them here): lost image rows are
# filled from their neighbours and their landmarks marked POSE_PT_DAMAGED, which the AU stage
# gives no weight. Prints ok/not ok/skip lines.
set -u
. tests/support/fixture.sh
scene=$B/default-scene
tfx_begin loss
for f in "$AB" "$B/libusb-replay.so" "$scene/INDEX.txt"; do [ -e "$f" ] || { echo "skip - loss_tracking: $f is not built"; exit 0; }; done
N=150
one() {   # one NAME LOSS: synthesise, replay, and leave NAME.log and NAME.csv
    "$AB" synth "$T/$1.pcap" --depth "$scene" --rgb "$scene" --frames $N --loss "$2" --seed 3 >"$T/$1.synth" 2>&1 ||
        { echo "not ok - loss_tracking: synth $1"; sed 's/^/#   /' "$T/$1.synth"; return 1; }
    "$AB" run --capture "$T/$1.pcap" --au-csv "$T/$1.csv" --set run.idle_timeout_ms=500 >"$T/$1.log" 2>&1
}
# The number after the first WORD of the total line:
# "total: t=5.5s depth 121 (21.9/s) video 125 (22.6/s) | ... frames damaged 257 dropped 0, skipped behind 54 | ..."
field() { grep "total:" "$T/$1.log" | awk -v w="$2" '{ for (i = 1; i < NF; i++) if ($i == w) { print $(i + 1) + 0; exit } }'; }
one clean 0 && one lossy 0.01 || exit 0
line=$(grep "total:" "$T/lossy.log")
echo "# $line"
depth=$(field lossy depth); video=$(field lossy video); skipped=$(field lossy behind); damaged=$(field lossy damaged)
delivered=$(( ${depth:-0} + ${video:-0} + ${skipped:-0} ))
echo "# delivered $delivered of $((2 * N)) frames ($damaged damaged)"
if [ $((delivered * 100)) -ge $((95 * 2 * N)) ]; then echo "ok - at 1 % loss $delivered of $((2 * N)) frames are delivered (>= 95 %)"
else echo "not ok - at 1 % loss only $delivered of $((2 * N)) frames are delivered"; tail -3 "$T/lossy.log" | sed 's/^/#   /'; fi
[ "${damaged:-0}" -gt $N ] && echo "ok - most delivered frames are damaged ($damaged): they are used, not dropped" ||
    echo "not ok - only ${damaged:-0} damaged frames: the loss did not reach the frames"
# Frames with a tracked face: distinct frame numbers with success = 1 in the OpenFace-layout CSV.
tracked=$(awk -F, 'NR > 1 && $5 + 0 == 1 { s[$1] = 1 } END { n = 0; for (k in s) n++; print n }' "$T/lossy.csv")
echo "# face tracked in $tracked of ${video:-0} processed video frames"
if [ "${video:-0}" -gt 0 ] && [ $((tracked * 100)) -ge $((90 * video)) ]; then echo "ok - at 1 % loss the face is tracked in $tracked of $video video frames (>= 90 %)"
else echo "not ok - at 1 % loss the face is tracked in $tracked of ${video:-0} video frames"; fi
conf() { awk -F, 'NR > 1 && $5 + 0 == 1 { s += $4; n++ } END { printf "%.3f", n ? s / n : 0 }' "$1"; }
echo "# mean face confidence: clean $(conf "$T/clean.csv"), 1 % loss $(conf "$T/lossy.csv")"
# Frame by frame (same frame numbers, same scene): the frames whose landmarks fall on a lost row
# count for less, so the lossy run's confidence is lower there, and higher almost nowhere.
set -- $(awk -F, 'FNR == 1 { next } NR == FNR { c[$1] = $4; next }
    ($1 in c) { n++; d = c[$1] - $4; if (d > 0.01) lo++; if (d < -0.01) hi++ } END { print n + 0, lo + 0, hi + 0 }' \
    "$T/clean.csv" "$T/lossy.csv")
echo "# frames in both runs $1: confidence lower at 1 % loss in $2, higher in $3"
if [ "$1" -gt 0 ] && [ $(($2 * 100)) -ge $((15 * $1)) ] && [ "$2" -ge $((5 * $3)) ]; then
    echo "ok - the damage shows in the confidence: lower in $2 of $1 frames, higher in $3"
else echo "not ok - the confidence does not show the damage: lower in $2 of $1 frames, higher in $3"; fi
