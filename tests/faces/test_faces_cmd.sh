#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_faces_cmd.sh — `avatarbox faces` on real photographs and on the default scene with depth; an
# image with no face gets a {"faces":0} record; --help documents every field.
set -u
. tests/support/fixture.sh
tfx_begin faces

# 1. Real photographs (dlib examples): every line is JSON with 68 points on both paths and a pose;
#    the fixed path's points round to within 2 px of the float path's (dlib's) integer points.
if [ -d "$DATA/faces/dlib-examples" ]; then
    $AB faces "$DATA/faces/dlib-examples/2008_002506.jpg" "$DATA/faces/dlib-examples/dogs.jpg" >"$T/f.json" 2>"$T/f.err"
    rc=$?
    n=$(jq -c 'select(.points)' "$T/f.json" | wc -l)
    check "faces exits 0 on two photographs ($n faces)" '[ $rc -eq 0 ] && [ "$n" -ge 3 ]'
    # an image without a face gets one record with "faces":0 and a line on stderr, exit status 0
    zero=$(jq -c 'select(.faces == 0) | .image' "$T/f.json")
    echo "# no-face record: $(grep dogs.jpg "$T/f.json"); stderr: $(grep 'no face' "$T/f.err")"
    check "dogs.jpg has no face: one {\"faces\":0} record, a message on stderr" \
        '[ "$(grep -c dogs.jpg "$T/f.json")" -eq 1 ] && [ "$zero" = "\"$DATA/faces/dlib-examples/dogs.jpg\"" ] &&
         grep -q "dogs.jpg: no face found" "$T/f.err"'
    bad=$(jq -c 'select(.points) | select((.points|length) != 68 or (.points_float|length) != 68 or .pose == null)' "$T/f.json" | wc -l)
    check "every face: 68 fixed points, 68 float points, a pose" '[ "$bad" -eq 0 ]'
    maxdev=$(jq 'select(.points) | [.points as $p | .points_float as $q | range(0;68) | (($p[.][0]-$q[.][0])|fabs), (($p[.][1]-$q[.][1])|fabs)] | max' "$T/f.json" | sort -n | tail -1)
    echo "# largest |fixed - float| coordinate difference: $maxdev px"
    check "fixed and float paths agree within 2 px" "awk -v m=$maxdev 'BEGIN { exit !(m <= 2.0) }'"
    pnp=$(jq -r 'select(.points) | .pose.method' "$T/f.json" | sort -u)
    check "without depth the pose comes from PnP" '[ "$pnp" = pnp ]'
else
    echo "skip - photographs: $DATA/faces not found (shared test data absent)"
fi

# 2. The default scene with registered depth: the pose comes from the 3D fit, at the head distance
#    the scene was built with; no point is occluded; a "hand" at 500 mm (about 40 cm in front of
#    the face) over the mouth marks every mouth point occluded and no eye point.
$AB dump $B/default-capture.pcap "$T/dump" --depth registered --frames 1 >/dev/null 2>&1
rgb=$(ls "$T"/dump/r-*.ppm | head -1); dep=$(ls "$T"/dump/d-*.pgm | head -1)
$AB faces "$rgb" --depth "$dep" >"$T/d.json" 2>"$T/d.err"
head_mm=$(awk 'NR == 2 { print $6 }' $B/default-scene/scene.txt)
z=$(jq '.pose.t_mm[2]' "$T/d.json" | head -1)
m=$(jq -r '.pose.method' "$T/d.json" | head -1)
echo "# default scene: pose $(jq -c '.pose' "$T/d.json" | head -1), scene head at $head_mm mm"
check "with depth the pose comes from the 3D fit" '[ "$m" = kabsch ]'
check "head distance within 60 mm of the scene's" "awk -v z=${z:-0} -v h=${head_mm:-0} 'BEGIN { d = z - h; if (d < 0) d = -d; exit !(d < 60) }'"
# nothing is in front of the default scene's face: a point that misfits the rigid model is an
# outlier, background beside the jaw is off the surface; neither is occlusion
occ_free=$(jq '.occluded | length' "$T/d.json" | head -1)
echo "# default scene, nothing in front of the face: ${occ_free:-?} of 68 points occluded"
check "no point occluded on the unobstructed default scene" '[ "${occ_free:-1}" -eq 0 ]'
# the hand: rows/columns around the mouth (points 48..67) set to 500 mm
jq -r '[.points[48:68][] ] | map(.[0]) | min, max' "$T/d.json" | head -2 >"$T/mx"
jq -r '[.points[48:68][] ] | map(.[1]) | min, max' "$T/d.json" | head -2 >"$T/my"
x0=$(sed -n 1p "$T/mx" | cut -d. -f1); x1=$(sed -n 2p "$T/mx" | cut -d. -f1)
y0=$(sed -n 1p "$T/my" | cut -d. -f1); y1=$(sed -n 2p "$T/my" | cut -d. -f1)
$B/tests/faces/pgm_patch "$dep" "$T/hand.pgm" $((x0 - 6)) $((y0 - 6)) $((x1 + 6)) $((y1 + 6)) 500
$AB faces "$rgb" --depth "$T/hand.pgm" >"$T/h.json" 2>/dev/null
occ_mouth=$(jq '[.occluded[] | select(. >= 48)] | length' "$T/h.json" | head -1)
occ_eyes=$(jq '[.occluded[] | select(. >= 36 and . < 48)] | length' "$T/h.json" | head -1)
echo "# hand over the mouth: $occ_mouth of 20 mouth points occluded, $occ_eyes eye points; pose $(jq -c '.pose' "$T/h.json" | head -1)"
check "a hand in front of the mouth marks the mouth points occluded, not the eyes" '[ "${occ_mouth:-0}" -eq 20 ] && [ "${occ_eyes:-1}" -eq 0 ]'
# a photograph-sized image with nothing in it (flat grey): the no-face record, exit 0 (no shared data needed)
printf 'P6 320 240 255\n' >"$T/grey.ppm"; head -c 230400 /dev/zero | tr '\0' '\200' >>"$T/grey.ppm"
$AB faces "$T/grey.ppm" >"$T/g.json" 2>"$T/g.err"
rc=$?
echo "# $(cat "$T/g.json") / $(grep 'no face' "$T/g.err")"
check "an image with no face: exit 0, one {\"faces\":0} record, 'no face found' on stderr (exit $rc)" \
    '[ $rc -eq 0 ] && [ "$(wc -l <"$T/g.json")" -eq 1 ] && [ "$(jq -c .faces "$T/g.json")" = 0 ] &&
     [ "$(jq -r .image "$T/g.json")" = "$T/grey.ppm" ] && grep -q "grey.ppm: no face found" "$T/g.err"'
cp "$T/grey.ppm" "$T/a\"b\\c.ppm"
$AB faces "$T/a\"b\\c.ppm" >"$T/q.json" 2>/dev/null
check "an image name with a quote and a backslash stays valid JSON" '[ "$(jq -r .image "$T/q.json")" = "$T/a\"b\\c.ppm" ]'
$AB faces --help >"$T/help.txt"
missing=""
for f in image face box box_dlib neighbors points points_float pose method yaw_deg pitch_deg roll_deg t_mm rms points_used occluded faces; do
    grep -q "\b$f\b" "$T/help.txt" || missing="$missing $f"
done
check "faces --help documents every field of the record and the exit status (missing:${missing:- none})" \
    '[ -z "$missing" ] && grep -q "Exit status: 0" "$T/help.txt"'
$AB faces "$T/nonexistent.jpg" >/dev/null 2>"$T/e.err"
rc=$?
check "a missing image is an error naming the file" '[ $rc -ne 0 ] && grep -q nonexistent.jpg "$T/e.err"'
exit 0
