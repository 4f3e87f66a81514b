#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_diff_freenect.sh — differential test: our driver (`avatarbox dump`) against Debian's
# libfreenect 0.5.3 (tests/replay/fn_peer), both over build/libusb-replay.so on the same captures.
# Clean captures: every depth frame (raw 11-bit, mm, registered) and every raw Bayer frame must be
# byte-identical. Fault captures: every frame both deliver undamaged must be identical; in every
# frame ours marks damaged, the undamaged rows must equal libfreenect's and every value where we
# differ must read "no reading" — while libfreenect's lost spans hold an earlier frame's bytes
# (counted as theirs_stale; asserted for the loss-type faults, documented in docs/kinect-driver.md).
set -u
. tests/support/fixture.sh
PEER=$B/tests/replay/fn_peer
CMP=$B/tests/diff/fk_compare
tfx_begin diff

ok() { echo "ok - $1"; }
bad() { echo "not ok - $1"; }
val() { sed -n "s/^$1 //p" "$2"; }

# run_pair NAME CAPTURE FRAMES DEPTHKIND -> $T/NAME.cmp
run_pair() {
    name=$1 cap=$2 n=$3 kind=$4
    $AB dump "$cap" "$T/$name.ours" --raw --depth "$kind" --frames "$n" >"$T/$name.ours.log" 2>&1
    AVATARBOX_REPLAY="$cap" AVATARBOX_REPLAY_SPEED=0 LD_PRELOAD="$SHIM" \
        $PEER -n "$n" -t 3 -d "$kind" -v bayer "$T/$name.theirs" >"$T/$name.theirs.log" 2>&1
    $CMP "$T/$name.ours" "$T/$name.theirs" >"$T/$name.cmp" 2>"$T/$name.cmp.err"
    echo "# $name: $(tr '\n' ' ' <"$T/$name.cmp")"
}

expect_identical() { # NAME FRAMES
    f=$T/$1.cmp
    dm=$(val depth_matched "$f"); di=$(val depth_identical "$f"); bm=$(val bayer_matched "$f"); bi=$(val bayer_identical "$f")
    if [ "${dm:-0}" -eq "$2" ] && [ "$di" -eq "$2" ] && [ "${bm:-0}" -eq "$2" ] && [ "$bi" -eq "$2" ]; then ok "$1: $2 depth and $2 Bayer frames identical to libfreenect"
    else bad "$1: expected $2 identical frames per stream"; cat "$T/$1.cmp.err" "$T/$1.ours.log" | tail -5 | sed 's/^/#   /'; fi
}

expect_damage_safe() { # NAME WANT_STALE(0|1)
    f=$T/$1.cmp
    cd_=$(val clean_differ "$f"); dg=$(val damaged_ours "$f"); de=$(val damaged_rows_clean_elsewhere "$f")
    mk=$(val damaged_rows_marked "$f"); st=$(val theirs_stale "$f"); dm=$(val depth_matched "$f")
    if [ -z "$cd_" ]; then bad "$1: comparison failed"; cat "$T/$1.cmp.err" | sed 's/^/#   /'; return; fi
    if [ "$cd_" -eq 0 ] && [ "$de" -eq "$dg" ] && [ "$mk" -eq "$dg" ] && [ "${dm:-0}" -gt 0 ]; then
        ok "$1: frames delivered clean by both identical; $dg damaged frames marked, rest of them identical"
    else bad "$1: clean_differ=$cd_ damaged=$dg rest_identical=$de marked=$mk"; fi
    if [ "$2" = 1 ]; then
        if [ "$dg" -gt 0 ] && [ "$st" -gt 0 ]; then ok "$1: libfreenect delivers stale bytes of an earlier frame in $st of those frames"
        else bad "$1: expected damaged frames with stale libfreenect data (damaged=$dg stale=$st)"; fi
    fi
}

for x in "$AB" "$SHIM" "$PEER" "$CMP"; do
    [ -e "$x" ] || { echo "not ok - setup: $x is missing (run make tests-build)"; exit 1; }
done

# 1. The real Kinect frames (webnect, model 1414), packetised as the device does it.
if [ -r "$DATA/kinect/webnect/depth.11bit.raw" ]; then
    $AB synth "$T/webnect.pcap" --depth "$DATA/kinect/webnect/depth.11bit.raw" \
        --bayer "$DATA/kinect/webnect/bayer.raw" --frames 8 --faults /dev/null >/dev/null 2>&1
    run_pair webnect "$T/webnect.pcap" 8 11bit
    expect_identical webnect 8
else
    echo "skip - webnect: $DATA/kinect/webnect not found (shared test data absent)"
fi

# 2. The moving synthetic scene: raw, mm and registered depth.
$AB synth "$T/scene.pcap" --depth "$SCENE" --rgb "$SCENE" --frames 24 --faults /dev/null >/dev/null 2>&1
for k in 11bit mm registered; do
    run_pair "scene-$k" "$T/scene.pcap" 24 $k
    expect_identical "scene-$k" 24
done

# 3. Every fault type of the synthesiser.
fault() { # NAME WANT_STALE SYNTH-OPTIONS...
    name=$1 st=$2; shift 2
    $AB synth "$T/$name.pcap" --depth "$SCENE" --rgb "$SCENE" --frames 24 --seed 11 "$@" >/dev/null 2>"$T/$name.synth.err" ||
        { bad "$name: synth failed"; sed "s/^/#   /" "$T/$name.synth.err"; return; }
    run_pair "$name" "$T/$name.pcap" 24 11bit
    expect_damage_safe "$name" "$st"
}
fault loss 1 --loss 0.0008
fault burst-short 1 --burst 3@4 --burst 5@9
fault burst-long 0 --burst 40@6
fault bad-magic 1 --bad-magic 6
fault bad-flag 0 --bad-flag 4
fault seq-jump 0 --seq-jump 4
fault truncate 1 --truncate 6
fault stall 0 --stall 5
fault unplug 0 --unplug 12
exit 0
