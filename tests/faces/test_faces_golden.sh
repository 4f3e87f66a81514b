#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_faces_golden.sh — `avatarbox faces --detector haar` on the eleven dlib example photographs prints, byte for
# byte, what the command printed before the face stages were wired through the stage runner
# (tests/faces/golden-dlib-examples.jsonl: 66 faces; image paths reduced to the file name), and the
# {"faces":0} record of dogs.jpg, the one example without a face.
set -u
. tests/support/fixture.sh
DIR=$DATA/faces/dlib-examples
GOLD=tests/faces/golden-dlib-examples.jsonl
if [ ! -d "$DIR" ]; then echo "skip - $DIR not found (shared test data absent)"; exit 0; fi
tfx_begin golden
(cd "$DIR" && ls ./*.jpg | sed 's|^\./||') >"$T/list"
(cd "$DIR" && xargs "$OLDPWD/$AB" faces --detector haar --models "$OLDPWD/$B/models" <"$T/list") >"$T/out.jsonl" 2>"$T/err"
rc=$?
n=$(grep -c '"face":' "$T/out.jsonl")
if [ $rc -eq 0 ]; then echo "ok - faces exits 0 on the example photographs ($n faces)"; else echo "not ok - faces exit status $rc: $(head -3 "$T/err")"; fi
if cmp -s "$GOLD" "$T/out.jsonl"; then
    echo "ok - output identical to the saved output ($(wc -l <"$GOLD") lines)"
else
    echo "not ok - output differs from $GOLD:"
    diff "$GOLD" "$T/out.jsonl" | cut -c1-160 | head -6 | sed 's/^/# /'
fi
exit 0
