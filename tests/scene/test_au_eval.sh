#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_au_eval.sh — avb-au-eval on small hand-made tables: a perfect estimate, one 3 frames late,
# one that leaks into turns, winks and brows, and a damaged file.
set -u
. tests/support/fixture.sh
EV=$B/avb-au-eval
tfx_begin au-eval

# Truth: 80 frames at 10 fps. AU12 rises over frames 6..8, holds 9..14, falls 15..16; a wink of the
# left eye on frames 22..25; the head turned 20 degrees on frames 30..36 (neutral face); neutral after.
awk 'BEGIN {
    printf "frame,timestamp_s,AU12,eyeBlinkLeft,yaw_deg,pitch_deg,roll_deg";
    for (k = 0; k < 68; k++) printf ",x_%d", k; for (k = 0; k < 68; k++) printf ",y_%d", k; printf "\n";
    split("0 0 0 0 0 0 0.5 1 1 1 1 1 1 1 1 0.5 0", a12, " ");
    for (f = 1; f <= 80; f++) {
        au12 = (f <= 17) ? a12[f] : 0;
        wink = (f >= 22 && f <= 25) ? 1 : 0; yaw = (f >= 30 && f <= 36) ? 20 : 0;
        printf "%d,%.4f,%.4f,%.4f,%.3f,0.000,0.000", f, (f - 1) / 10, au12, wink, yaw;
        for (k = 0; k < 136; k++) printf ",100.000"; printf "\n";
    } }' > "$T/truth.csv"
# Estimates in OpenFace layout (", " between fields): DELAY frames late, with LEAK into the turn
# (AU12_r), the other eye (avb_AU45_R) and a brow (AU01_r) during the wink, and avb_AU12_L = LEAK / 3
# on the neutral frames 60..63.
mkest() {
    awk -F, -v D="$1" -v L="$2" -v J="${3:-0}" 'NR > 1 { a[NR - 1] = $3; w[NR - 1] = $4; y[NR - 1] = $5; n = NR - 1 }
    END {
        print "frame, face_id, timestamp, confidence, success, AU01_r, AU12_r, AU45_r, avb_AU12_L, avb_AU12_R, avb_AU45_L, avb_AU45_R";
        for (f = 1; f <= n; f++) {
            g = f - D; au = (g >= 1) ? a[g] : 0; wk = (g >= 1) ? w[g] : 0;
            turn = (y[f] != 0) ? L : 0; other = (w[f] != 0) ? 1.3 * L : 0; brow = (w[f] != 0) ? 2.5 * L : 0;
            side = (f >= 60 && f <= 63) ? L / 3 : 0; jit = (f >= 9 && f <= 14) ? J * (f % 2 ? 1 : -1) : 0;
            printf "%d, 0, %.3f, 0.98, 1, %.3f, %.3f, %.3f, %.3f, %.3f, %.3f, %.3f\n", f, (f - 1) / 10, brow, 5 * au + 5 * turn + 5 * jit, 2.5 * wk, au + side, au, wk, other;
        } }' "$T/truth.csv"
}
mkest 0 0 > "$T/perfect.csv"
mkest 3 0 > "$T/late3.csv"
mkest 0 0.3 > "$T/leaky.csv"
mkest 0 0 0.02 > "$T/jitter.csv"

$EV "$T/truth.csv" "$T/perfect.csv" --min-r 0.999 --max-latency 0 --max-turn-leak 0 --max-wink 0 --max-blink-brow 0 --min-neutral 1 >"$T/p.out" 2>&1
rc=$?
sed 's/^/# /' "$T/p.out"
check "a perfect estimate passes tight thresholds (exit 0)" '[ $rc -eq 0 ] && grep -q "^result: PASS" "$T/p.out"'
check "a perfect estimate: AU12 r = 1.000 (also before 3 s), latency +0.0, 1 of 1 episodes" 'grep -Eq "^AU12 +AU12_r +0.20 +1.000 +1.000 +\+0.0 +1/1" "$T/p.out"'
check "a perfect estimate: neutral 30 of 30 frames" 'grep -q "^neutral: 30 of 30 .*: 1.000" "$T/p.out"'
check "a perfect estimate: the wink on avb_AU45_L r = 1.000" 'grep -Eq "^eyeBlinkLeft +avb_AU45_L +1.00 +1.000" "$T/p.out"'

$EV "$T/truth.csv" "$T/late3.csv" --max-latency 1 >"$T/l.out" 2>&1
rc=$?
sed 's/^/# /' "$T/l.out"
check "3 frames late: latency +3.0 on AU12 and the wink" 'grep -Eq "^AU12 +AU12_r .* \+3.0 +1/1" "$T/l.out" && grep -Eq "^eyeBlinkLeft .* \+3.0 +1/1" "$T/l.out"'
check "3 frames late: r below 1 (AU12 r < 0.95)" 'awk "/^AU12 +AU12_r/ { exit !(\$4 < 0.95) }" "$T/l.out"'
check "3 frames late misses --max-latency 1 (exit 1, named)" '[ $rc -eq 1 ] && grep -q "latency of AU12/AU12_r 3.0 > 1" "$T/l.out"'
$EV "$T/truth.csv" "$T/late3.csv" --max-latency 3 >/dev/null 2>&1
check "3 frames late meets --max-latency 3 (exit 0)" '[ $? -eq 0 ]'
$EV "$T/truth.csv" "$T/late3.csv" --offset 3 >"$T/o.out" 2>&1
check "--offset 3 realigns the late estimate (latency +0.0, r 1.000)" 'grep -Eq "^AU12 +AU12_r +0.20 +1.000 .* \+0.0" "$T/o.out"'

$EV "$T/truth.csv" "$T/leaky.csv" --max-turn-leak 0.1 --max-wink 0.2 --max-blink-brow 0.1 --min-neutral 0.9 >"$T/k.out" 2>&1
rc=$?
sed 's/^/# /' "$T/k.out"
check "leaks measured: turn 0.300 (AU12_r), other eye 0.390, brow 0.150, neutral 26 of 30" 'grep -q "largest AU 0.300 (AU12_r" "$T/k.out" && grep -q "other eye at most 0.390" "$T/k.out" && grep -q "largest brow change 0.150 (AU01_r)" "$T/k.out" && grep -q "^neutral: 26 of 30 .*: 0.867" "$T/k.out"'
check "leaks miss their thresholds (exit 1, each named)" '[ $rc -eq 1 ] && grep -q "turn leak 0.300 > 0.1" "$T/k.out" && grep -q "wink leak 0.390 > 0.2" "$T/k.out" && grep -q "blink brow change 0.150 > 0.1" "$T/k.out" && grep -q "neutral stability 0.867 < 0.9" "$T/k.out"'

$EV "$T/truth.csv" "$T/jitter.csv" --max-jitter 0.01 >"$T/j.out" 2>&1
rc=$?
check "+-0.02 alternating on the held smile: jitter 0.0400, misses --max-jitter 0.01 (exit 1)" '[ $rc -eq 1 ] && grep -Eq "^AU12 +AU12_r .* 0.0400$" "$T/j.out" && grep -q "jitter of AU12/AU12_r 0.0400 > 0.01" "$T/j.out"'

sed '5s/0.98/zero/' "$T/perfect.csv" > "$T/bad.csv"
$EV "$T/truth.csv" "$T/bad.csv" >/dev/null 2>"$T/b.err"
rc=$?
check "a damaged estimate is an error naming file, line and column (exit 2)" '[ $rc -eq 2 ] && grep -q "bad.csv:5: column .confidence.: .zero. is not a number" "$T/b.err"'
$EV "$T/truth.csv" "$T/nonexistent.csv" >/dev/null 2>"$T/n.err"
check "a missing estimate is an error naming it (exit 2)" '[ $? -eq 2 ] && grep -q nonexistent.csv "$T/n.err"'
exit 0
