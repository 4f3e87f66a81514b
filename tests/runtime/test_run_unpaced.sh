#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_run_unpaced.sh — `avatarbox run` with AVATARBOX_REPLAY_SPEED=0 (as fast as taken) runs the
# replay at the loop's pace (kin_set_backpressure): every frame of the capture is processed (the
# shim's stats file counts the frames it delivered; the loop's total line the frames it processed),
# none skipped behind, with faces on (the loop is slower than the shim). Prints the throughput.
# Two such runs write byte-identical --au-csv files: the loop takes both streams' frames in the
# order the device completed them, so which depth frame a video frame meets never depends on
# how far the event thread ran ahead (before, two runs differed in most rows after the first
# second, and by a row at the start).
. tests/support/fixture.sh
tfx_need run_unpaced "$AB" "$SHIM" "$CAP"
tfx_begin unpaced

AVATARBOX_REPLAY_SPEED=0 AVATARBOX_REPLAY_STATS="$T/stats" "$AB" run --capture "$CAP" --au-csv "$T/a.csv" \
    --set run.stats_interval_ms=0 --set run.idle_timeout_ms=1000 >"$T/out" 2>&1
rc=$?
v() { sed -n "s/^$1 //p" "$T/stats" | head -1; }
total=$(grep 'total:' "$T/out")
depth=$(echo "$total" | sed -n 's/.*total: t=[0-9.]*s depth \([0-9]*\) .*/\1/p')
video=$(echo "$total" | sed -n 's/.*total: t=[0-9.]*s depth [0-9]* ([0-9.]*\/s) video \([0-9]*\) .*/\1/p')
skipped=$(echo "$total" | sed -n 's/.*skipped behind \([0-9]*\).*/\1/p')
echo "# $(grep 'throughput:' "$T/out")"
echo "# shim delivered depth $(v ep82_frames) video $(v ep81_frames); loop processed depth $depth video $video, skipped $skipped"
if [ $rc -eq 0 ] && [ -n "$depth" ] && [ "$(v ep82_frames)" = "$depth" ] && [ "$(v ep81_frames)" = "$video" ] &&
   [ "${depth:-0}" -gt 100 ] && [ "$skipped" = 0 ] && [ "$(v end_of_capture)" = 1 ]; then
    pass "SPEED=0: every frame the shim delivered was processed, none skipped"
else
    fail "SPEED=0: every frame the shim delivered was processed, none skipped" "exit $rc" "$total" "$(cat "$T/stats")"
fi
grep -q 'throughput: .* video frames/s' "$T/out" && pass "the throughput is printed" || fail "the throughput is printed" "$(tail -5 "$T/out")"
AVATARBOX_REPLAY_SPEED=0 "$AB" run --capture "$CAP" --au-csv "$T/b.csv" \
    --set run.stats_interval_ms=0 --set run.idle_timeout_ms=1000 >"$T/out2" 2>&1
rows=$(($(wc -l <"$T/a.csv") - 1))
echo "# two SPEED=0 runs: $rows and $(($(wc -l <"$T/b.csv") - 1)) AU rows"
if [ "$rows" -gt 100 ] && cmp -s "$T/a.csv" "$T/b.csv"; then
    pass "two SPEED=0 runs write byte-identical --au-csv files"
else
    fail "two SPEED=0 runs write byte-identical --au-csv files" "$(cmp "$T/a.csv" "$T/b.csv" 2>&1)" "$(tail -3 "$T/out2")"
fi
exit 0
