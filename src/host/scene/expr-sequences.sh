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
data=${AVATARBOX_SHARED_DATA:-../shared/data}
for f in "$B/avb-mkscene" "$B/default-scene/astronaut.png" "$script"; do
    [ -e "$f" ] || { echo "expr-sequences: $f not found (run make first)" >&2; exit 1; }
done
one() {   # NAME PHOTO [avb-mkscene options]
    name=$1; photo=$2; shift 2
    mkdir -p "$out/$name"
    rm -f "$out/$name"/[rd]-*.p?m
    "$B/avb-mkscene" "$photo" "$out/$name" --script "$script" "$@" 2>"$out/$name/mkscene.log" || {
        echo "expr-sequences: $name failed:" >&2; cat "$out/$name/mkscene.log" >&2; exit 1; }
    frames=$(($(wc -l <"$out/$name/truth.csv") - 1))
    if [ "${CAPTURE:-0}" = 1 ]; then
        "$B/avatarbox" synth --force "$out/$name.pcap" --depth "$out/$name" --rgb "$out/$name" --frames "$frames" --faults /dev/null >/dev/null 2>&1
    fi
    echo "expr-sequences: $name: $frames frames, $(grep -c . "$out/$name/INDEX.txt") files, $(sed -n 's/^z0_mm //p' "$out/$name/fit.txt") mm -> $out/$name"
}
one astronaut "$B/default-scene/astronaut.png"
if [ ! -d "$data/faces/lfpw-train" ]; then
    echo "expr-sequences: $data/faces/lfpw-train not found (shared test data absent): the astronaut only"
    exit 0
fi
i=0
for pts in "$data"/faces/lfpw-train/*.pts; do
    [ "$i" -lt "$n" ] || break
    photo=${pts%.pts}.png
    [ -e "$photo" ] || continue
    one "lfpw-$(basename "${pts%.pts}")" "$photo" --pts "$pts" --face-mm 900
    i=$((i + 1))
done
