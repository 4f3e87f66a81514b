#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_au_plot.sh — avb-au-plot (against a truth and the estimate alone), avb-au-frames (the frames
# at the peaks) and `make run`'s AU figure step (src/host/scene/run-au-plot.sh) on hand-made tables,
# then the step on the default scene's own truth when it is built: PNGs written with the expected
# size, bad input a clear error with exit 2.
set -u
. tests/support/fixture.sh
PLOT=$B/avb-au-plot FRAMES=$B/avb-au-frames
tfx_begin au-plot
# "W H" of a PNG, from its IHDR chunk (bytes 16..23, big-endian)
pngsize() { od -An -tu1 -j16 -N8 "$1" 2>/dev/null | awk '{ printf "%d %d", (($1 * 256 + $2) * 256 + $3) * 256 + $4, (($5 * 256 + $6) * 256 + $7) * 256 + $8 }'; }
ispng() { [ "$(od -An -c -j1 -N3 "$1" 2>/dev/null | tr -d ' ')" = "PNG" ]; }
# panels of 90 px, 14 px apart, under a 30 px title, above a 40 px time axis
height() { echo $((30 + $1 * 104 + 40)); }

# Truth: 60 frames at 30 fps, AU12 held on frames 10..25, a left wink on 40..44, yaw 20 on 50..55.
awk 'BEGIN {
    printf "frame,timestamp_s,AU12,eyeBlinkLeft,yaw_deg,pitch_deg,roll_deg";
    for (k = 0; k < 68; k++) printf ",x_%d", k; for (k = 0; k < 68; k++) printf ",y_%d", k; printf "\n";
    for (f = 1; f <= 60; f++) {
        printf "%d,%.4f,%d,%d,%d,0,0", f, (f - 1) / 30, (f >= 10 && f <= 25), (f >= 40 && f <= 44), (f >= 50 && f <= 55) * 20;
        for (k = 0; k < 136; k++) printf ",100"; printf "\n";
    } }' > "$T/truth.csv"
# Estimate in OpenFace layout with our face ids (1 and a second face 2 on a few frames), landmarks
# on a 60 x 60 px square around (320, 240), the AUs following the truth, one row of face 1 not
# successful (frame 30), and a one-frame spike of AU45 on frame 5 (the 3-frame mean ignores it).
awk 'BEGIN {
    printf "frame, face_id, timestamp, confidence, success, pose_Rx, pose_Ry, pose_Rz";
    for (k = 0; k < 68; k++) printf ", x_%d", k; for (k = 0; k < 68; k++) printf ", y_%d", k;
    printf ", AU01_r, AU02_r, AU04_r, AU12_r, AU25_r, AU26_r, AU45_r, avb_AU45_L, avb_AU45_R, arkit_eyeBlinkLeft\n";
    for (f = 1; f <= 60; f++) for (id = 1; id <= (f >= 20 && f <= 24 ? 2 : 1); id++) {
        au12 = (f >= 11 && f <= 26) ? 4.5 - (f == 18) : 0; wink = (f >= 40 && f <= 44) ? 0.9 : 0;
        if (f == 5) wink = 1;   # spike: the left-eye column jumps on one frame only
        yaw = (f >= 50 && f <= 55) ? 0.349 : 0;
        printf "%d, %d, %.3f, 0.90, %d, 0.000, %.3f, 0.000", f, id, (f - 1) * 0.05, !(f == 30 && id == 1), yaw;
        for (k = 0; k < 68; k++) printf ", %.1f", 290 + (k % 8) * 60 / 7;
        for (k = 0; k < 68; k++) printf ", %.1f", 210 + int(k / 8) * 60 / 8;
        printf ", 0.00, 0.00, 0.00, %.2f, %.2f, 0.00, %.2f, %.2f, 0.00, %.2f\n", au12, au12 / 3, wink * 2.5, wink, wink;
    } }' > "$T/est.csv"

# --- against the truth: 2 targets + the pose panel
$PLOT "$T/truth.csv" "$T/est.csv" "$T/vs.png" 2>"$T/vs.err"
rc=$?
sed 's/^/# /' "$T/vs.err"
check "truth vs estimate: exit 0, a PNG of 1200 x $(height 3) (2 targets + pose)" '[ $rc -eq 0 ] && ispng "$T/vs.png" && [ "$(pngsize "$T/vs.png")" = "1200 $(height 3)" ]'
check "truth vs estimate: the default face is the one with the most successful rows (1)" 'grep -q "face 1 ->" "$T/vs.err"'
$PLOT "$T/truth.csv" "$T/est.csv" "$T/vs1.png" --columns arkit_eyeBlinkLeft --width 640 2>/dev/null
check "truth vs estimate, --columns arkit_eyeBlinkLeft --width 640: 640 x $(height 2)" '[ $? -eq 0 ] && [ "$(pngsize "$T/vs1.png")" = "640 $(height 2)" ]'

# --- the estimate alone
$PLOT - "$T/est.csv" "$T/alone.png" --fps 30 --mark 18:AU12,42:AU45 2>"$T/alone.err"
rc=$?
sed 's/^/# /' "$T/alone.err"
check "estimate alone, default columns: exit 0, 1200 x $(height 8) (7 main AUs + pose)" '[ $rc -eq 0 ] && ispng "$T/alone.png" && [ "$(pngsize "$T/alone.png")" = "1200 $(height 8)" ]'
check "estimate alone: face 1, its 60 rows" 'grep -q "60 rows of face 1" "$T/alone.err"'
$PLOT - "$T/est.csv" "$T/two.png" --columns AU12_r,avb_AU45_L --width 800 --face 2 2>"$T/two.err"
check "estimate alone, 2 columns of face 2, --width 800: 800 x $(height 3)" '[ $? -eq 0 ] && [ "$(pngsize "$T/two.png")" = "800 $(height 3)" ] && grep -q "5 rows of face 2" "$T/two.err"'
cut -d, -f1-5,145- "$T/est.csv" > "$T/nopose.csv"
$PLOT - "$T/nopose.csv" "$T/nopose.png" --columns AU12_r 2>/dev/null
check "estimate alone without pose columns: no pose panel (1200 x $(height 1))" '[ $? -eq 0 ] && [ "$(pngsize "$T/nopose.png")" = "1200 $(height 1)" ]'

# --- bad input: exit 2 and a message naming the file, line, column or option
sed '5s/, 0\.00, 0\.00, 0\.00, /, 0.00, zero, 0.00, /' "$T/est.csv" > "$T/bad.csv"
$PLOT - "$T/bad.csv" "$T/bad.png" 2>"$T/bad.err"
rc=$?
sed 's/^/# /' "$T/bad.err"
check "a damaged CSV: exit 2, 'bad.csv:5: column ... is not a number', no PNG" '[ $rc -eq 2 ] && grep -q "bad.csv:5: column .AU02_r.: .zero. is not a number" "$T/bad.err" && [ ! -e "$T/bad.png" ]'
$PLOT "$T/truth.csv" "$T/bad.csv" "$T/bad.png" 2>"$T/bad2.err"
check "a damaged CSV against a truth: exit 2, named" '[ $? -eq 2 ] && grep -q "bad.csv:5: column" "$T/bad2.err"'
head -3 "$T/est.csv" > "$T/short.csv"; echo "1, 1, 0.1" >> "$T/short.csv"
$PLOT - "$T/short.csv" "$T/bad.png" 2>"$T/short.err"
check "a row with too few fields: exit 2, 'short.csv:4: 3 fields'" '[ $? -eq 2 ] && grep -q "short.csv:4: 3 fields, the header has" "$T/short.err"'
$PLOT - "$T/est.csv" "$T/bad.png" --columns AU12_r,AU99_r 2>"$T/col.err"
check "an unknown --columns name: exit 2, named" '[ $? -eq 2 ] && grep -q "est.csv: no column .AU99_r." "$T/col.err"'
$PLOT - "$T/est.csv" "$T/bad.png" --face 7 2>"$T/face.err"
check "a face with no rows: exit 2, named" '[ $? -eq 2 ] && grep -q "fewer than 2 successful rows of face 7" "$T/face.err"'
$PLOT - "$T/est.csv" "$T/bad.png" --fps abc 2>"$T/fps.err"
check "--fps abc: exit 2, named" '[ $? -eq 2 ] && grep -q "\-\-fps .abc." "$T/fps.err"'
$PLOT - "$T/nonexistent.csv" "$T/bad.png" 2>"$T/none.err"
check "a missing estimate: exit 2, named" '[ $? -eq 2 ] && grep -q "nonexistent.csv" "$T/none.err"'
$PLOT "$T/est.csv" "$T/est.csv" "$T/bad.png" 2>"$T/nt.err"
check "an estimate given as the truth: exit 2, 'not a ground-truth table'" '[ $? -eq 2 ] && grep -q "not a ground-truth table" "$T/nt.err"'

# --- the frames at the peaks (a folder of images stands for the video: frame n = the n-th image)
mkdir -p "$T/video" "$T/thumbs"
for f in $(seq 1 60); do cp "$T/alone.png" "$T/video/$(printf %03d "$f").png"; done
$FRAMES "$T/video" "$T/est.csv" "$T/thumbs" --columns AU12_r,AU45_r,AU26_r --height 120 --md "$T/peaks.md" --img-link img >"$T/peaks.txt" 2>"$T/frames.err"
rc=$?
sed 's/^/# /' "$T/peaks.txt" "$T/frames.err"
check "frames: AU12_r peaks at frame 12 (the first whose 3-frame mean is the plateau), value 4.50" '[ $rc -eq 0 ] && grep -q "^peak AU12_r frame 12 t 0.367 value 4.50 png $T/thumbs/au_peak_AU12.png" "$T/peaks.txt"'
check "frames: AU45_r peaks in the wink (frame 41), not on the one-frame spike (frame 5)" 'grep -q "^peak AU45_r frame 41 " "$T/peaks.txt"'
check "frames: AU26_r never rises: no peak, no picture" 'grep -q "^peak AU26_r none" "$T/peaks.txt" && [ ! -e "$T/thumbs/au_peak_AU26.png" ]'
check "frames: thumbnails 96 x 120 (4:5 around the landmarks)" '[ "$(pngsize "$T/thumbs/au_peak_AU12.png")" = "96 120" ] && [ "$(pngsize "$T/thumbs/au_peak_AU45.png")" = "96 120" ]'
check "frames: the Markdown table links the pictures and bolds the peak value" 'grep -q "(img/au_peak_AU12.png)" "$T/peaks.md" && grep -q "^| AU12_r | \*\*4.50\*\* | 0.00 |" "$T/peaks.md"'
$FRAMES "$T/video" "$T/bad.csv" "$T/thumbs" 2>"$T/fbad.err"
check "frames: a damaged CSV is exit 2, named" '[ $? -eq 2 ] && grep -q "bad.csv:5: column" "$T/fbad.err"'
mkdir -p "$T/short-video"; cp "$T/video/001.png" "$T/video/002.png" "$T/short-video/"
$FRAMES "$T/short-video" "$T/est.csv" "$T/thumbs" 2>"$T/fshort.err"
check "frames: a video shorter than the estimate is exit 2, named" '[ $? -eq 2 ] && grep -q "short-video: ends at frame 2" "$T/fshort.err"'

# --- make run's step, on a build directory holding the hand-made truth
mkdir -p "$T/b/default-scene"
cp "$T/truth.csv" "$T/b/default-scene/truth.csv"
ln -s "$(pwd)/$PLOT" "$T/b/avb-au-plot"; ln -s "$(pwd)/$B/avb-au-eval" "$T/b/avb-au-eval"
src/host/scene/run-au-plot.sh "$T/b" "$T/est.csv" "$T/b/au-plot.png" --frames 60 >"$T/run.out" 2>&1
rc=$?
sed 's/^/# /' "$T/run.out"
check "run step: exit 0, the PNG (1200 x $(height 3)) and the line saying where it is" '[ $rc -eq 0 ] && [ "$(pngsize "$T/b/au-plot.png")" = "1200 $(height 3)" ] && grep -q "^au plot: $T/b/au-plot.png" "$T/run.out"'
check "run step: one line of r per scripted target (AU12, eyeBlinkLeft)" '[ "$(grep -c "^au eval: r AU12 [01]\.[0-9]*, eyeBlinkLeft [01]\.[0-9]* (59 of 60 frames matched" "$T/run.out")" = 1 ]'
src/host/scene/run-au-plot.sh "$T/b" "$T/est.csv" "$T/b/k.png" --kinect >"$T/k.out" 2>&1
check "run step with --kinect: skipped with a message, exit 0, no PNG" '[ $? -eq 0 ] && grep -q "au plot: skipped" "$T/k.out" && [ ! -e "$T/b/k.png" ]'
src/host/scene/run-au-plot.sh "$T/b" "$T/bad.csv" "$T/b/bad.png" >"$T/rb.out" 2>&1
check "run step on a damaged CSV: exit 2, the file named" '[ $? -eq 2 ] && grep -q "bad.csv:5: column" "$T/rb.out"'
src/host/scene/run-au-plot.sh "$T/b" "$T/missing.csv" "$T/b/m.png" >"$T/rm.out" 2>&1
check "run step without the CSV: exit 2, named" '[ $? -eq 2 ] && grep -q "missing.csv missing" "$T/rm.out"'

# --- the step on the default scene's truth, with an estimate made from that truth (r = 1 each)
if [ -s "$B/default-scene/truth.csv" ]; then
    # AUnn_r = 5 x the command, arkit_* = the command; AU45 and a wink: each column sees the
    # activation of its side (au_csv.h: left = AU45 + eyeBlinkLeft, AU45_r = the mean of the sides)
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) { if ($i == "timestamp_s") a = i + 1; if ($i == "yaw_deg") z = i; if ($i == "AU45") b = i; if ($i == "eyeBlinkLeft") w = i }
                       printf "frame, face_id, timestamp, confidence, success";
                       for (i = a; i < z; i++) if ($i ~ /^AU[0-9]+$/) { printf ", AU%02d_r", substr($i, 3); s[i] = 5 } else { printf ", arkit_%s", $i; s[i] = 1 }
                       printf "\n"; next }
             { l = (b ? $b : 0) + (w ? $w : 0); if (l > 1) l = 1
               printf "%d, 1, %.3f, 0.90, 1", $1, $2
               for (i = a; i < z; i++) printf ", %.4f", i == b ? 5 * (l + $b) / 2 : i == w ? l : $i * s[i]; printf "\n" }' \
        "$B/default-scene/truth.csv" > "$T/self.csv"
    src/host/scene/run-au-plot.sh "$B" "$T/self.csv" "$T/self.png" >"$T/self.out" 2>&1
    rc=$?
    sed 's/^/# /' "$T/self.out"
    n=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) { if ($i == "timestamp_s") a = i; if ($i == "yaw_deg") z = i }; print z - a - 1; exit }' "$B/default-scene/truth.csv")
    check "default scene: the step plots $n targets + pose (1200 x $(height $((n + 1))))" '[ $rc -eq 0 ] && [ "$(pngsize "$T/self.png")" = "1200 $(height $((n + 1)))" ]'
    check "default scene: the truth as estimate gives r 1.000 for every target" 'grep "^au eval: r " "$T/self.out" | sed "s/^au eval: r //; s/ (.*//" | tr , "\n" | awk "{ if (\$2 != \"1.000\") bad = 1; k++ } END { exit bad || k != $n }"'
else
    echo "skip - the step on the default scene ($B/default-scene/truth.csv not built)"
fi
exit 0
