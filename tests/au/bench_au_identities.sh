#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# bench_au_identities.sh — the default scene's expressions (src/host/scene/default.script) played by
# several identities through the whole pipeline (make bench): the default photograph (the astronaut,
# build/default-capture.pcap) and the first AU_IDENTITIES (default 5) LFPW training photographs of
# ../shared/data/faces/lfpw-train (or $AVATARBOX_SHARED_DATA), each fitted with its human .pts
# points and placed 900 mm away (avb-mkscene, then `avatarbox synth`; about 2 minutes per identity
# on a loaded 2-core host, kept in build/au-identities/NAME and reused while the script and the
# photograph are older). Each identity: `avatarbox run --capture --au-csv`, scored by avb-au-eval
# against the targets of docs/au.md (r >= 0.9, latency <= 2, neutral >= 0.95, turn leak <= 0.1,
# brows in blinks <= 0.05, wink leak <= 0.1), on the face id with the most rows; one line of
# figures per identity (r / latency per target, neutral share, turn leak, face id / ids seen).
# Without the shared data it says so and scores the astronaut only. Prints, does not fail on a
# missed threshold (the figures are the result; docs/au.md 9 lists them).
set -u
B=${B:-build}
. src/host/scene/identities.sh
N=${AU_IDENTITIES:-5}
SCRIPT=src/host/scene/default.script
O=$B/au-identities
mkdir -p "$O"
for f in "$B/avb-mkscene" "$B/avatarbox" "$B/avb-au-eval" "$B/default-capture.pcap" "$B/default-scene/truth.csv"; do
    [ -e "$f" ] || { echo "bench_au_identities: $f not found (run make first)" >&2; exit 1; }
done
THR="--min-r 0.9 --min-neutral 0.95 --max-turn-leak 0.1 --max-blink-brow 0.05 --max-wink 0.1 --max-latency 2"

col() {   # FILE TARGET FIELD: a field of the target's first (bilateral) line
    awk -v t="$2" -v f="$3" '$1 == t { print $f; exit }' "$1"
}
score() {   # NAME TRUTH CSV: the face id with the most rows (a track lost and found again gets a new id)
    ev=$O/$1.eval.txt
    id=$(awk -F', ' 'NR > 1 { n[$2]++ } END { b = 1; for (k in n) if (n[k] > n[b]) b = k; print b }' "$3")
    tracks=$(awk -F', ' 'NR > 1 { n[$2]++ } END { c = 0; for (k in n) c++; print c }' "$3")
    "$B/avb-au-eval" "$2" "$3" --face "$id" $THR > "$ev" 2>&1
    neu=$(sed -n 's/^neutral: .*: \([0-9.]*\)$/\1/p' "$ev")
    leak=$(sed -n 's/^turn leak: .*largest AU \([0-9.]*\) .*$/\1/p' "$ev")
    res=$(sed -n 's/^result: //p' "$ev")
    printf '%-18s' "$1"
    for t in AU12 AU1 AU2 AU4 AU26 AU45 eyeBlinkLeft; do printf ' %6s/%-4s' "$(col "$ev" $t 4)" "$(col "$ev" $t 6)"; done
    printf ' %6s %6s %3s/%-3s %s\n' "$neu" "$leak" "$id" "$tracks" "$res"
}
printf '%-18s' identity
for t in AU12 AU1 AU2 AU4 AU26 AU45 wink; do printf ' %11s' "$t r/lat"; done
printf ' %6s %6s %7s %s\n' neutr leak "id/ids" "result (thresholds: $THR)"

"$B/avatarbox" run --capture "$B/default-capture.pcap" --au-csv "$O/astronaut.csv" > "$O/astronaut.log" 2>&1 || { tail -5 "$O/astronaut.log" >&2; exit 1; }
score astronaut "$B/default-scene/truth.csv" "$O/astronaut.csv"

identity() {   # NAME PHOTO PTS: its capture made (or reused while newer than the script and the photo), played, scored
    d=$O/$1
    if [ ! -f "$O/$1.pcap" ] || [ "$SCRIPT" -nt "$O/$1.pcap" ] || [ "$2" -nt "$O/$1.pcap" ]; then
        identity_scene "$1" "$2" "$d" "$SCRIPT" --pts "$3" --face-mm 900 || return 0
        identity_capture "$1" "$d" "$O/$1.pcap" || return 0
        rm -f "$d"/[rd]-*.p?m
    fi
    "$B/avatarbox" run --capture "$O/$1.pcap" --au-csv "$O/$1.csv" > "$O/$1.log" 2>&1 || {
        echo "$1: avatarbox run failed:"; tail -3 "$O/$1.log"; return 0; }
    score "$1" "$d/truth.csv" "$O/$1.csv"
}
rc=0; identities_lfpw "$N" identity || rc=$?
[ "$rc" != 2 ] || echo "skip: $IDENTITIES_LFPW absent (the shared data): the astronaut only"
