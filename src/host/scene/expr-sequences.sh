#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# expr-sequences.sh OUTDIR [N] [SCRIPT] — expression sequences with ground truth for several
# identities: the default photograph (astronaut) and the first N (default 5) LFPW training
# photographs of ../shared/data/faces/lfpw-train (or $AVATARBOX_SHARED_DATA), each fitted with its
# human .pts points and placed 900 mm away. Each identity gets OUTDIR/NAME/ with the frames
# (r-NNN.ppm, d-NNN.pgm, INDEX.txt), truth.csv, scene.txt and fit.txt; with CAPTURE=1 also
# OUTDIR/NAME.pcap (`avatarbox synth`, replayable with `avatarbox run --capture`).
# SCRIPT defaults to src/host/scene/default.script. Run from the repository root after `make`.
set -eu
out=${1:?usage: expr-sequences.sh OUTDIR [N] [SCRIPT]}
n=${2:-5}
script=${3:-src/host/scene/default.script}
B=${B:-build}
for f in "$B/avb-mkscene" "$B/default-scene/astronaut.png" "$script"; do
    [ -e "$f" ] || { echo "expr-sequences: $f not found (run make first)" >&2; exit 1; }
done
. src/host/scene/identities.sh
one() {   # NAME PHOTO [PTS]
    name=$1; photo=$2
    if [ $# -gt 2 ]; then set -- --pts "$3" --face-mm 900; else set --; fi
    identity_scene "expr-sequences: $name" "$photo" "$out/$name" "$script" "$@" || exit 1
    if [ "${CAPTURE:-0}" = 1 ]; then identity_capture "expr-sequences: $name" "$out/$name" "$out/$name.pcap" || exit 1; fi
    echo "expr-sequences: $name: $(identity_frames "$out/$name") frames, $(grep -c . "$out/$name/INDEX.txt") files, $(sed -n 's/^z0_mm //p' "$out/$name/fit.txt") mm -> $out/$name"
}
one astronaut "$B/default-scene/astronaut.png"
rc=0; identities_lfpw "$n" one || rc=$?
if [ "$rc" = 2 ]; then
    echo "expr-sequences: $IDENTITIES_LFPW not found (shared test data absent): the astronaut only"
fi
