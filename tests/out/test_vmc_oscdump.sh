#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_vmc_oscdump.sh — VMC into liblo's oscdump (a third-party OSC decoder): `avatarbox run --vmc`
# on the default capture; oscdump must print the 52 ARKit names (exact case) and the VRM 0.x
# presets as /VMC/Ext/Blend/Val with types "sf", one /VMC/Ext/Blend/Apply per frame, the head as
# /VMC/Ext/Bone/Pos "sfffffff" "Head", /VMC/Ext/OK "iiii" and /VMC/Ext/T "f". And: nothing of
# ours listens on a port while it runs.
set -u
. tests/support/fixture.sh
tfx_begin vmc
if ! command -v oscdump >/dev/null; then echo "skip - VMC into oscdump: liblo-tools not installed (config/packages.debian: test liblo-tools)"; exit 0; fi

PORT=$((40000 + $$ % 20000))
oscdump -L "$PORT" >"$T/osc.txt" 2>"$T/osc.err" &
OD=$!; PIDS="$PIDS $OD"
sleep 0.5
$AB run --capture $B/default-capture.pcap --vmc "127.0.0.1:$PORT" --ifm "127.0.0.1:$((PORT + 1))" >"$T/run.log" 2>&1 &
RUN=$!; PIDS="$PIDS $RUN"
sleep 2
# while it runs: no socket of the avatarbox process is in LISTEN or bound to a wildcard address for receiving
listen=0
if [ -d /proc/$RUN/fd ]; then
    for ino in $(ls -l /proc/$RUN/fd 2>/dev/null | sed -n 's/.*socket:\[\([0-9]*\)\].*/\1/p'); do
        # TCP LISTEN (state 0A) or a UDP socket without a remote peer (rem_address 00000000:0000)
        grep -q " $ino " /proc/net/tcp /proc/net/tcp6 2>/dev/null && awk -v i="$ino" '$10 == i && $4 == "0A" { f = 1 } END { exit !f }' /proc/net/tcp /proc/net/tcp6 && listen=$((listen + 1))
        awk -v i="$ino" '$10 == i && $3 ~ /^0+:0000$/ { f = 1 } END { exit !f }' /proc/net/udp /proc/net/udp6 2>/dev/null && listen=$((listen + 1))
    done
fi
wait $RUN
rc=$?
sleep 0.3
kill $OD 2>/dev/null
wait $OD 2>/dev/null
cut -d' ' -f2- "$T/osc.txt" >"$T/m.txt"
frames=$(grep -c '^/VMC/Ext/Blend/Apply *$' "$T/m.txt")
vf=$(sed -n 's/.*total: t=[0-9.]*s depth [0-9]* ([0-9.]*\/s) video \([0-9]*\) .*/\1/p' "$T/run.log")
echo "# $(wc -l <"$T/m.txt") OSC messages, $frames frames; run: $(grep 'udp:' "$T/run.log" | sed 's/^I //')"
grep -m3 'Blend/Val\|Bone/Pos\|Ext/OK' "$T/m.txt" | sed 's/^/# /'
check "run --vmc exits 0" '[ $rc -eq 0 ]'
check "no listening socket while the outputs run ($listen)" '[ "$listen" -eq 0 ]'
# A result overtaken in the triple buffer on a loaded machine is never sent (latest state wins).
over=$(sed -n 's/.*output thread: [0-9]* results taken, \([0-9]*\) overtaken.*/\1/p' "$T/run.log" | head -1)
check "one /VMC/Ext/Blend/Apply per processed video frame ($frames of ${vf:-?}, ${over:-?} overtaken)" \
    '[ "$frames" -ge 30 ] && [ -n "${vf:-}" ] && [ -n "${over:-}" ] && [ "$frames" -eq $((vf - over)) ] && [ "$over" -le $((vf / 10)) ]'
missing=0
for n in eyeBlinkLeft eyeLookDownLeft eyeLookInLeft eyeLookOutLeft eyeLookUpLeft eyeSquintLeft eyeWideLeft \
         eyeBlinkRight eyeLookDownRight eyeLookInRight eyeLookOutRight eyeLookUpRight eyeSquintRight eyeWideRight \
         jawForward jawLeft jawRight jawOpen mouthClose mouthFunnel mouthPucker mouthLeft mouthRight mouthSmileLeft \
         mouthSmileRight mouthFrownLeft mouthFrownRight mouthDimpleLeft mouthDimpleRight mouthStretchLeft \
         mouthStretchRight mouthRollLower mouthRollUpper mouthShrugLower mouthShrugUpper mouthPressLeft mouthPressRight \
         mouthLowerDownLeft mouthLowerDownRight mouthUpperUpLeft mouthUpperUpRight browDownLeft browDownRight \
         browInnerUp browOuterUpLeft browOuterUpRight cheekPuff cheekSquintLeft cheekSquintRight noseSneerLeft \
         noseSneerRight tongueOut Blink_L Blink_R A I U E O Joy Angry Sorrow Fun; do
    c=$(grep -c "^/VMC/Ext/Blend/Val sf \"$n\" [0-9.]*$" "$T/m.txt")
    [ "$c" = "$frames" ] || { missing=$((missing + 1)); echo "# $n: $c of $frames frames"; }
done
check "all 52 ARKit names and 11 VRM presets, exact case, types sf, once per frame" '[ "$missing" -eq 0 ]'
names=$(grep '^/VMC/Ext/Blend/Val' "$T/m.txt" | awk '{ print $3 }' | sort -u | wc -l)
check "no other blendshape names ($names distinct)" '[ "$names" -eq 63 ]'
check "every Blend/Val has exactly the types sf" '! grep "^/VMC/Ext/Blend/Val" "$T/m.txt" | grep -qv "^/VMC/Ext/Blend/Val sf "'
check "head as /VMC/Ext/Bone/Pos sfffffff \"Head\" once per frame" '[ "$(grep -c "^/VMC/Ext/Bone/Pos sfffffff \"Head\" " "$T/m.txt")" = "$frames" ]'
check "/VMC/Ext/OK iiii once per frame, tracking 1 when the face is there" '[ "$(grep -c "^/VMC/Ext/OK iiii 1 3 0 [01]$" "$T/m.txt")" = "$frames" ] && grep -q "^/VMC/Ext/OK iiii 1 3 0 1$" "$T/m.txt"'
check "/VMC/Ext/T f once per frame" '[ "$(grep -c "^/VMC/Ext/T f [0-9.]*$" "$T/m.txt")" = "$frames" ]'
check "the head rotation is a unit quaternion" 'grep "^/VMC/Ext/Bone/Pos" "$T/m.txt" | awk "{ n = \$7 * \$7 + \$8 * \$8 + \$9 * \$9 + \$10 * \$10; if (n < 0.999 || n > 1.001) bad++ } END { exit bad > 0 }"'
