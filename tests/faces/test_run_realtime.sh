#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_run_realtime.sh — `avatarbox run --input VIDEO --realtime` plays a video at its own rate: a
# 4 s clip at 8 fps made here (`avatarbox preview` of a short schedule, MJPG: 33 frames) takes at
# least about 4 s of wall time with --realtime, and as long as the face stages take without it. Only a lower
# bound on the paced run is asserted (a loaded machine can only make it slower); both wall times
# and their ratio are printed. --realtime without --input is a usage error.
set -u
. tests/support/fixture.sh
tfx_begin realtime
now() { date +%s.%N; }

printf 'fps 8\nduration 4\nkey 1 AU12=0.8\nkey 2 AU12=0\nkey 3 jawOpen=0.6\nkey 4 jawOpen=0\n' >"$T/clip.sched"
if ! $AB preview --schedule "$T/clip.sched" --out "$T/clip.avi" --png-dir "$T/png" --png-every 100 --size 160x180 \
        >"$T/preview.log" 2>&1; then
    echo "not ok - the test clip could not be made"; sed 's/^/#   /' "$T/preview.log" | tail -5
    exit 0
fi
frames=$(sed -n 's/.*: \([0-9]*\) frames of .* at 8 fps.*/\1/p' "$T/preview.log")
len=$(awk -v n=${frames:-1} 'BEGIN { printf "%.3f", (n - 1) / 8 }')
echo "# test clip: ${frames:-?} frames at 8 fps, $len s from the first frame to the last"

t0=$(now); $AB run --input "$T/clip.avi" >"$T/fast.log" 2>&1; rc_fast=$?; t1=$(now)
$AB run --input "$T/clip.avi" --realtime >"$T/rt.log" 2>&1; rc_rt=$?; t2=$(now)
fast=$(awk -v a=$t0 -v b=$t1 'BEGIN { printf "%.2f", b - a }')
rt=$(awk -v a=$t1 -v b=$t2 'BEGIN { printf "%.2f", b - a }')
echo "# wall time: ${fast} s as fast as it decodes, ${rt} s with --realtime (ratio $(awk -v f=$fast -v r=$rt 'BEGIN { printf "%.2f", (f > 0) ? r / f : 0 }'))"
echo "# $(grep 'frames/s' "$T/fast.log")"
echo "# $(grep 'realtime:' "$T/rt.log")"
played=$(sed -n 's/.*realtime: \([0-9.]*\) s of video played in \([0-9.]*\) s.*/\2/p' "$T/rt.log")
span=$(sed -n 's/.*realtime: \([0-9.]*\) s of video played.*/\1/p' "$T/rt.log")
n_rt=$(sed -n 's/.*total: \([0-9]*\) frames.*/\1/p' "$T/rt.log")
skipped=$(sed -n 's/.*, \([0-9]*\) frame(s) skipped behind.*/\1/p' "$T/rt.log")
check "both runs end with status 0 (fast $rc_fast, realtime $rc_rt)" '[ $rc_fast -eq 0 ] && [ $rc_rt -eq 0 ]' "$T/rt.log"
check "the paced run follows the clip's timeline: $len s (${span:-?} s)" \
    "awk -v s=${span:-0} -v l=$len 'BEGIN { d = s - l; if (d < 0) d = -d; exit !(l > 3 && d < 0.05) }'" "$T/rt.log"
check "with --realtime the clip takes at least 90% of its length on the clock (${played:-?} s played, ${rt} s wall)" \
    "awk -v p=${played:-0} -v w=$rt -v l=$len 'BEGIN { exit !(p >= 0.9 * l && w >= 0.9 * l) }'" "$T/rt.log"
check "every frame is processed or counted as skipped behind (${n_rt:-?} + ${skipped:-?} = ${frames:-?})" \
    '[ -n "$n_rt" ] && [ -n "$skipped" ] && [ $((n_rt + skipped)) -eq "${frames:-0}" ]' "$T/rt.log"
check "without --realtime the run says it went as fast as the video decodes" \
    'grep -q "as fast as they decode; --realtime plays the video at its own rate" "$T/fast.log"' "$T/fast.log"
$AB run --realtime --frames 1 >"$T/usage.log" 2>&1
rc=$?
check "--realtime without --input is a usage error (exit $rc)" \
    '[ $rc -eq 2 ] && grep -q "realtime goes with --input" "$T/usage.log"' "$T/usage.log"
exit 0
