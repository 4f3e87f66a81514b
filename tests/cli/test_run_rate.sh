#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_run_rate.sh — the total line of `avatarbox run` gives each stream's rate over the streaming
# time (first frame to last), not over the whole run: a 60-frame capture synthesised at 30 fps and
# replayed at its own speed, then 3 s of idle wait (run.idle_timeout_ms) before the replay ends,
# reads about 30/s, where the rate over the run is about 12/s. The bounds are wide (20..40/s): a
# loaded machine stretches the replay a little, never by the idle wait.
set -u
. tests/support/fixture.sh
tfx_begin rate

$AB synth "$T/s.pcap" --depth $B/default-scene --rgb $B/default-scene --frames 60 --seed 3 >"$T/synth.log" 2>&1
$AB run --capture "$T/s.pcap" --set faces.enabled=false --set run.idle_timeout_ms=3000 >"$T/run.log" 2>&1
rc=$?
line=$(grep "total:" "$T/run.log")
echo "# $line"
secs=$(echo "$line" | sed -n 's/.*total: t=\([0-9.]*\)s .*/\1/p')
depth=$(echo "$line" | sed -n 's/.*total: t=[0-9.]*s depth 60 (\([0-9.]*\)\/s).*/\1/p')
video=$(echo "$line" | sed -n 's/.* video 60 (\([0-9.]*\)\/s).*/\1/p')
span=$(echo "$line" | sed -n 's/.*rates over \([0-9.]*\) s of streaming.*/\1/p')
echo "# run ${secs:-?} s, streaming ${span:-?} s: depth ${depth:-?}/s, video ${video:-?}/s (over the run: $(awk -v s=${secs:-0} 'BEGIN { printf "%.1f", (s > 0) ? 60 / s : 0 }')/s)"
check "the replay of 60 frames ran (exit $rc)" '[ $rc -eq 0 ] && [ -n "$depth" ] && [ -n "$video" ]' "$T/run.log"
check "the total's rates are over the streaming time: depth ${depth:-?}/s and video ${video:-?}/s within 20..40 of 30" \
    "awk -v d=${depth:-0} -v v=${video:-0} 'BEGIN { exit !(d >= 20 && d <= 40 && v >= 20 && v <= 40) }'" "$T/run.log"
check "the total line names the streaming time (${span:-?} s of a ${secs:-?} s run)" \
    "awk -v a=${span:-0} -v t=${secs:-0} 'BEGIN { exit !(a > 1.5 && a < t - 2) }'" "$T/run.log"
exit 0
