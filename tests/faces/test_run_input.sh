#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_run_input.sh — `avatarbox run --input` on real video (one person making expressions) and on
# a folder of photographs: faces found and tracked with stable ids, errors name the file.
set -u
B=${B:-build}
AB=$B/avatarbox
DATA=${AVATARBOX_SHARED_DATA:-../shared/data}
T=$(mktemp -d "${TMPDIR:-/tmp}/avb-input.XXXXXX")
trap 'rm -rf "$T"' EXIT
check() { if eval "$2"; then echo "ok - $1"; else echo "not ok - $1"; fi; }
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
$AB run --input "$T/missing.avi" >"$T/e.log" 2>&1
rc=$?
check "a missing input is an error naming it" '[ $rc -ne 0 ] && grep -q missing.avi "$T/e.log"'
exit 0
