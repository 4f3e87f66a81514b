#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_preview_cmd.sh — `preview --demo` leaves an MJPG .avi and PNG frames; a bad schedule fails
# with FILE:LINE; the framebuffer backend writes a fake-geometry file. Uses build/blendtool (the
# same code as `avatarbox preview`) and build/basis/face.avbs.
tool=build/blendtool
blob=build/basis/face.avbs
d=build/test-preview
if [ ! -x "$tool" ] || [ ! -f "$blob" ]; then echo "not ok - preview_demo: $tool or $blob missing (make)"; exit 1; fi
rm -rf "$d"; mkdir -p "$d"
if "$tool" preview --demo --basis "$blob" --out "$d/demo.avi" --png-every 90 --size 160x180 >"$d/out.txt" 2>&1; then
    sz=$(wc -c <"$d/demo.avi")
    riff=$(head -c 4 "$d/demo.avi"); avi=$(dd if="$d/demo.avi" bs=1 skip=8 count=4 2>/dev/null)
    npng=$(ls "$d"/demo_png/frame_*.png 2>/dev/null | wc -l)
    sig=$(od -An -c -N4 "$d/demo_png/frame_0000.png" | tr -d ' ')
    if [ "$riff" = RIFF ] && [ "$avi" = "AVI " ] && grep -q MJPG "$d/demo.avi" && [ "$sz" -gt 100000 ] &&
       [ "$npng" -eq 4 ] && [ "$sig" = "211PNG" ]; then
        echo "ok - preview_demo ($sz bytes, $npng PNGs: $(cat "$d/out.txt"))"
    else
        echo "not ok - preview_demo: riff '$riff' '$avi' size $sz pngs $npng sig '$sig'"
    fi
else
    echo "not ok - preview_demo: exit status $?"; sed 's/^/# /' "$d/out.txt"
fi
printf 'fps 30\nkey 1.0 AU12=1 AU77=0.5\n' >"$d/bad.sched"
if "$tool" preview --schedule "$d/bad.sched" --basis "$blob" --out - >"$d/bad.txt" 2>&1; then
    echo "not ok - preview_bad_schedule: accepted"
elif grep -q "$d/bad.sched:2: unknown target 'AU77'" "$d/bad.txt"; then
    echo "ok - preview_bad_schedule"
else
    echo "not ok - preview_bad_schedule: message"; sed 's/^/# /' "$d/bad.txt"
fi
printf 'fps 10\nduration 0.5\nkey 0.5 jawOpen=1\n' >"$d/jaw.sched"
if "$tool" preview --schedule "$d/jaw.sched" --basis "$blob" --out - --size 160x180 --fb "$d/fb.raw" \
        --fb-geometry 320x200x32 >"$d/fb.txt" 2>&1; then
    sz=$(wc -c <"$d/fb.raw")
    # non-zero bytes: the face (not only the cleared screen)
    nz=$(od -An -v -tu1 "$d/fb.raw" | tr -s ' ' '\n' | grep -cv '^0*$')
    if [ "$sz" -eq 256000 ] && [ "$nz" -gt 50000 ]; then echo "ok - preview_fb_file ($nz non-zero bytes)"
    else echo "not ok - preview_fb_file: size $sz, non-zero $nz"; fi
else
    echo "not ok - preview_fb_file: exit status"; sed 's/^/# /' "$d/fb.txt"
fi
# a camera image beside the avatar: 64x48 PPM scaled to the 180-px panel height (240 px wide)
{ printf 'P6\n64 48\n255\n'; head -c 9216 /dev/zero | tr '\0' '\310'; } >"$d/cam.ppm"
if "$tool" preview --schedule "$d/jaw.sched" --basis "$blob" --out - --png-dir "$d/beside" --size 160x180 \
        --beside "$d/cam.ppm" >"$d/beside.txt" 2>&1; then
    # PNG IHDR: width and height are the big-endian u32 at bytes 16 and 20
    wh=$(od -An -tu1 -j16 -N8 "$d/beside/frame_0000.png" | awk '{print $3*256+$4 "x" $7*256+$8}')
    if [ "$wh" = "400x180" ]; then echo "ok - preview_beside_camera ($wh)"; else echo "not ok - preview_beside_camera: $wh"; fi
else
    echo "not ok - preview_beside_camera: exit status"; sed 's/^/# /' "$d/beside.txt"
fi
