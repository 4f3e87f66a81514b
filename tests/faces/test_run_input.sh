#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_run_input.sh — `avatarbox run --input` on real video (one person making expressions) and on
# a folder of photographs: faces found and tracked with stable ids, errors name the file.
set -u
. tests/support/fixture.sh
tfx_begin input
VIDEO=$DATA/faces/expression-video/default.wmv
if [ -r "$VIDEO" ]; then
    $AB run --input "$VIDEO" --frames 200 --overlay "$T/ov.png" >"$T/v.log" 2>&1
    rc=$?
    total=$(grep "total:" "$T/v.log")
    echo "# $total"
    n=$(echo "$total" | sed -n 's/.*total: \([0-9]*\) frames.*/\1/p')
    with=$(echo "$total" | sed -n 's/.*a face in \([0-9]*\) of them.*/\1/p')
    ids=$(echo "$total" | sed -n 's/.*, \([0-9]*\) track ids.*/\1/p')
    check "video: 200 frames decoded and processed" '[ $rc -eq 0 ] && [ "${n:-0}" -eq 200 ]'
    check "video: the face is tracked in at least 85% of the frames ($with)" '[ "${with:-0}" -ge 170 ]'
    check "video: one person, at most 2 track ids ($ids)" '[ "${ids:-99}" -ge 1 ] && [ "${ids:-99}" -le 2 ]'
    check "video: overlay PNG written" '[ -s "$T/ov.png" ] && head -c 8 "$T/ov.png" | grep -q PNG'
else
    echo "skip - video: $VIDEO not found (shared test data absent)"
fi
if [ -d "$DATA/faces/lfpw-train" ]; then
    $AB run --input "$DATA/faces/lfpw-train" --set run.stats_interval_ms=1 >"$T/d.log" 2>&1
    rc=$?
    imgs=$(ls "$DATA/faces/lfpw-train" | grep -ci '\.\(jpg\|png\)$')
    with=$(sed -n 's/.*a face in \([0-9]*\) of them.*/\1/p' "$T/d.log")
    echo "# folder: $(grep 'total:' "$T/d.log")"
    check "folder of $imgs photographs: a face in every one" '[ $rc -eq 0 ] && [ "${with:-0}" -eq "$imgs" ]'
else
    echo "skip - folder: $DATA/faces/lfpw-train not found (shared test data absent)"
fi
# OpenCV is a plugin loaded at the first decode: the binary does not link it (start-up, memory)
check "avatarbox does not link OpenCV (build/avatarbox-cv.so is loaded by --input)" \
    '! ldd "$AB" | grep -q opencv && [ -f "$(dirname "$AB")/avatarbox-cv.so" ]'
printf 'P6 64 48 255\n' >"$T/one.ppm"; head -c 9216 /dev/zero >>"$T/one.ppm"
AVATARBOX_CV_LIB="$T/no-such-cv.so" $AB run --input "$T/one.ppm" >"$T/p.log" 2>&1
rc=$?
check "a missing OpenCV plugin is an error naming it (exit $rc)" \
    '[ $rc -eq 1 ] && grep -q "no-such-cv.so: cannot load the OpenCV plugin" "$T/p.log"'
$AB run --input "$T/missing.avi" >"$T/e.log" 2>&1
rc=$?
check "a missing input is an error naming it" '[ $rc -ne 0 ] && grep -q "missing.avi: no such file" "$T/e.log"'
$AB run --input /dev/video97 >"$T/dev.log" 2>&1
rc=$?
echo "# $(grep 'video97' "$T/dev.log" | head -1)"
check "a missing camera is reported as no such device, not as a format OpenCV lacks (exit $rc)" \
    '[ $rc -ne 0 ] && grep -q "/dev/video97: no such device" "$T/dev.log" && ! grep -q "format not supported" "$T/dev.log"'
# Images over the size limits: refused by their header before decoding (OpenCV used to throw
# through C and abort with status 134); in a folder the bad file is skipped and the rest runs.
printf 'P5 100000 100000 255\n' >"$T/big.pgm"
$AB faces "$T/big.pgm" >"$T/f.log" 2>&1
rc=$?
check "faces: an oversized PGM is an error naming the file and the limit (exit $rc)" \
    '[ $rc -eq 1 ] && grep -q "big.pgm: the PNM header says 100000x100000 pixels, outside the limit of 8192" "$T/f.log"'
mkdir "$T/imgs"
printf 'P6 64 48 255\n' >"$T/imgs/a.ppm"; head -c 9216 /dev/zero >>"$T/imgs/a.ppm"
cp "$T/big.pgm" "$T/imgs/b.pgm"
cp "$T/imgs/a.ppm" "$T/imgs/c.ppm"
$AB run --input "$T/imgs" >"$T/i.log" 2>&1
rc=$?
check "run --input DIR: the oversized image is skipped, the others run (exit $rc)" \
    '[ $rc -eq 0 ] && grep -q "b.pgm: skipped" "$T/i.log" && grep -q "total: 2 frames" "$T/i.log"'
exit 0
