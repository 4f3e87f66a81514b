#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_convert_progress.sh — the model converters (lm_convert, cascade_convert, hog_convert) print
# one summary line each when stderr is a log (no bars, no '\r'), naming input, output and what was
# converted; on a terminal (AVATARBOX_PROGRESS=tty, see src/core/progress.h) a bar redrawn with
# '\r' and erased, then the same line; an error on a terminal starts a line of its own. The
# models they write are byte for byte those of the build (build/models).
set -u
. tests/support/fixture.sh
tfx_begin conv
check() { if eval "$2"; then echo "ok - $1"; else echo "not ok - $1"; cut -c1-300 "$3" 2>/dev/null | tr '\r' '~' | tail -5 | sed 's/^/#   /'; fi; }
LM_DAT=/usr/share/dlib/shape_predictor_68_face_landmarks.dat
HAAR=/usr/share/opencv4/haarcascades/haarcascade_frontalface_alt2.xml
LBP=/usr/share/opencv4/lbpcascades/lbpcascade_frontalface_improved.xml
cr=$(printf '\r')

one_line() { # NAME LOG OUT PATTERN: exactly one line, no carriage return, the pattern, OUT as the build's
    ol_name=$1; ol_log=$2; ol_out=$3; ol_pat=$4
    ol_n=$(wc -l <"$ol_log")
    echo "# $ol_name: $(cat "$ol_log")"
    check "$ol_name: one summary line in a log ($ol_n), no carriage return, naming input, output and content" \
        '[ "$ol_n" -eq 1 ] && ! grep -q "$cr" "$ol_log" && grep -q -e "$ol_pat" "$ol_log" && [ ! -e "$ol_out.tmp" ]' "$ol_log"
    if [ -r "$B/models/$(basename "$ol_out")" ]; then
        check "$ol_name: the model is byte for byte the build's" 'cmp -s "$ol_out" "$B/models/$(basename "$ol_out")"' "$ol_log"
    fi
}

if [ -r "$LM_DAT" ]; then
    env -u AVATARBOX_PROGRESS $B/lm_convert "$LM_DAT" "$T/lm68.bin" 2>"$T/lm.log"
    one_line lm_convert "$T/lm.log" "$T/lm68.bin" "$LM_DAT (99.7 MB) -> $T/lm68.bin (.*): 68 points, 15 cascades x 500 trees"
    AVATARBOX_PROGRESS=tty $B/lm_convert --float "$LM_DAT" "$T/lm68_ref.bin" 2>"$T/lmt.log"
    bars=$(tr '\r' '\n' <"$T/lmt.log" | grep -c '\] *[0-9]*%')
    last=$(tr '\r' '\n' <"$T/lmt.log" | tail -1 | sed 's/^\x1b\[K//')
    echo "# lm_convert on a terminal: $bars bar redraws, then: $last"
    check "lm_convert on a terminal: the bar redrawn in place (parse, quantise, write), erased, then the summary" \
        '[ "$bars" -ge 50 ] && [ "$(wc -l <"$T/lmt.log")" -eq 1 ] && echo "$last" | grep -q "^lm_convert: .* -> $T/lm68_ref.bin (.*, with the float section)" &&
         grep -q "quantise" "$T/lmt.log" && grep -q "write " "$T/lmt.log"' "$T/lmt.log"
    head -c 3000000 "$LM_DAT" >"$T/cut.dat"
    AVATARBOX_PROGRESS=tty $B/lm_convert "$T/cut.dat" "$T/cut.bin" 2>"$T/cut.log"
    rc=$?
    errline=$(tr '\r' '\n' <"$T/cut.log" | grep "offset" | sed 's/^\x1b\[K//')
    check "a truncated model on a terminal: exit 1, the error on a line of its own (not after the bar), no output" \
        '[ $rc -eq 1 ] && echo "$errline" | grep -q "^lm_convert: $T/cut.dat: offset [0-9]*: field .*truncated" && [ ! -e "$T/cut.bin" ] && [ ! -e "$T/cut.bin.tmp" ]' "$T/cut.log"
else
    echo "skip - lm_convert: $LM_DAT absent (Debian package libdlib-data)"
fi
if [ -r "$HAAR" ] && [ -r "$LBP" ]; then
    env -u AVATARBOX_PROGRESS $B/cascade_convert "$HAAR" "$T/face_cascade.bin" 2>"$T/haar.log"
    one_line cascade_convert "$T/haar.log" "$T/face_cascade.bin" "$HAAR -> $T/face_cascade.bin ([0-9]* bytes, crc32 [0-9a-f]*): Haar 20x20 window, 20 stages"
    env -u AVATARBOX_PROGRESS $B/cascade_convert "$LBP" "$T/face_cascade_lbp.bin" 2>"$T/lbp.log"
    one_line "cascade_convert LBP" "$T/lbp.log" "$T/face_cascade_lbp.bin" "-> $T/face_cascade_lbp.bin (.*): LBP 45x45 window"
    AVATARBOX_PROGRESS=tty $B/cascade_convert "$HAAR" "$T/c2.bin" 2>"$T/haart.log"
    bars=$(tr '\r' '\n' <"$T/haart.log" | grep -c 'stages *\[')
    check "cascade_convert on a terminal: a bar per stage ($bars), erased, then the summary" \
        '[ "$bars" -eq 20 ] && tr "\r" "\n" <"$T/haart.log" | tail -1 | grep -q "cascade_convert: $HAAR -> $T/c2.bin"' "$T/haart.log"
else
    echo "skip - cascade_convert: OpenCV's cascades absent (Debian package opencv-data)"
fi
if [ -x $B/hog_convert ]; then
    env -u AVATARBOX_PROGRESS $B/hog_convert "$T/face_hog.bin" 2>"$T/hog.log"
    one_line hog_convert "$T/hog.log" "$T/face_hog.bin" "dlib get_frontal_face_detector -> $T/face_hog.bin (57796 bytes, crc32 [0-9a-f]*): 5 detectors"
else
    echo "skip - hog_convert not built (no dlib)"
fi
exit 0
