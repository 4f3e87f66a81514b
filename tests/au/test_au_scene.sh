#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_au_scene.sh — the whole pipeline on the default scene: `avatarbox run --au-csv` replays
# build/default-capture.pcap (the astronaut photograph playing a smile, a brow raise, a frown, a jaw
# drop, blinks, a wink and +-30 degree head turns) and build/avb-au-eval scores the CSV against
# build/default-scene/truth.csv. The thresholds are the figures of docs/au.md ("The default
# scene") with a margin for frames the loaded build host skips; the engine of before (smoothed
# landmarks, absolute priors, two-frame attack filter) fails every one of them.
set -u
. tests/support/fixture.sh
TRUTH=$B/default-scene/truth.csv
if [ ! -f "$CAP" ] || [ ! -f "$TRUTH" ]; then echo "ok - # SKIP $CAP or $TRUTH missing (make builds them)"; exit 0; fi
tfx_begin au-scene

# At the loop's pace (SPEED=0: every frame processed, none skipped on a loaded machine); the stages
# run on the sensor's frame clock, so the rows are the same as at the recorded pace.
AVATARBOX_REPLAY_SPEED=0 "$B/avatarbox" run --capture "$CAP" --au-csv "$T/est.csv" > "$T/run.log" 2>&1
rc=$?
check "avatarbox run --au-csv on the default capture exits 0" "[ $rc -eq 0 ]"
[ $rc -eq 0 ] || tail -5 "$T/run.log" | sed 's/^/# /'
rows=$(($(wc -l < "$T/est.csv") - 1))
check "the CSV has rows for most of the 420 frames ($rows; a loaded host skips some)" "[ $rows -ge 250 ]"

ev() { "$B/avb-au-eval" "$TRUTH" "$T/est.csv" --face 1 "$@" > "$T/ev.txt" 2>&1; }
ev
sed 's/^/# /' "$T/ev.txt"
# per-AU correlation of every scripted target (the wink's arkit_eyeBlinkLeft is the weakest)
ev --min-r 0.35
check "every scripted target correlates (r >= 0.35; AU1, AU2, AU4, AU26 >= 0.9 below)" "[ $? -eq 0 ]"
for au in AU01_r AU02_r AU04_r AU26_r; do
    r=$(awk -v c="$au" '$2 == c { print $4; exit }' "$T/ev.txt")
    check "$au r $r >= 0.9" "awk -v r='$r' 'BEGIN { exit !(r >= 0.9) }'"
done
# onset latency (half the peak, frames late): the dead zone opened by a consistent onset (docs/au.md
# 4) takes AU2 from +3..4 to +1 (AU1, AU4, AU26 0..1); AU12 stays +4 (the landmark fit's steps)
for au in AU01_r AU02_r AU04_r AU26_r; do
    l=$(awk -v c="$au" '$2 == c { print $6; exit }' "$T/ev.txt")
    check "$au latency $l <= 2 frames" "awk -v l='$l' 'BEGIN { exit !(l + 0 <= 2 && l != \"-\") }'"
done
r=$(awk '$2 == "AU12_r" { print $4; exit }' "$T/ev.txt")
# restored to 0.8 (docs/au.md "The default scene": 0.92..0.94 with the gated rest recovery)
check "AU12_r r $r >= 0.8" "awk -v r='$r' 'BEGIN { exit !(r >= 0.8) }'"
# blinks and the wink: the rows' measured noise (docs/au.md 4) lets the wink's small lid travel out
# of the filter's band (AU45_r 0.90, 3 of 3 found on the left eye; 0.72 and 2 of 3 with noise_floor 1)
r=$(awk '$2 == "AU45_r" { print $4; exit }' "$T/ev.txt")
check "AU45_r r $r >= 0.8" "awk -v r='$r' 'BEGIN { exit !(r >= 0.8) }'"
found=$(awk '$1 == "avb_AU45_L" { print $6; exit }' "$T/ev.txt")
check "left eye: both blinks and the wink found ($found)" "[ '$found' = 3/3 ]"
ev --min-neutral 0.9
check "neutral stability >= 0.9 of settled neutral frames" "[ $? -eq 0 ]"
ev --max-blink-brow 0.05 --max-wink 0.1
check "blink isolation (brows <= 0.05) and wink leak (<= 0.1)" "[ $? -eq 0 ]"
ev --max-turn-leak 0.1
check "head-turn leak (<= 0.1; measured 0.011 with the turning-head term move_sigma 0.05, 0.162 without it (move_sigma 0), 0.26..0.38 without the nose-wing and mouth-width pairs, 0.47..0.54 at each point's lifted depth, the old engine 0.96)" "[ $? -eq 0 ]"
# jitter is printed above, not checked: frames the loaded host skips make single large steps
