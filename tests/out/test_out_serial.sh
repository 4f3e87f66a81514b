#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_out_serial.sh — the display line end to end over socat pty pairs: `avatarbox run --serial`
# on the default capture with `avatarbox display` decoding every frame; the same through a
# fault-injecting relay (bit flips, lost bytes, garbage bursts, lost delimiters): the display
# resyncs, counts the errors and accepts no frame that was not sent; the line unplugged and
# plugged in again mid-run (the box reopens it); a configuration too big for its baud rate is
# refused naming the settings; the portable decoder object calls nothing outside itself.
set -u
. tests/support/fixture.sh
tfx_begin serial
num() { sed -n "s/.*[ ]$1=\([0-9]*\).*/\1/p" "$2" | tail -1; }
pair() {   # pair NAME_A NAME_B: a pty pair with stable names; prints socat's pid
    socat pty,raw,echo=0,link="$T/$1" pty,raw,echo=0,link="$T/$2" >/dev/null 2>&1 &
    echo $!
    i=0; while [ ! -e "$T/$1" ] || [ ! -e "$T/$2" ]; do sleep 0.1; i=$((i + 1)); [ $i -gt 50 ] && break; done
}

if ! command -v socat >/dev/null; then echo "skip - serial end to end: socat not installed (config/packages.debian: test socat)"; exit 0; fi

# 1. Clean line: every frame the box sends is decoded, no error, no gap; the avatar is rendered.
P1=$(pair box disp); PIDS="$PIDS $P1"
$AB display --port "$T/disp" --until-end --idle-ms 8000 --hex --png "$T/avatar.png" >"$T/d1.out" 2>"$T/d1.err" &
D1=$!; PIDS="$PIDS $D1"
sleep 0.3
$AB run --capture "$CAP" --serial "$T/box" >"$T/r1.log" 2>&1
rc=$?
wait $D1
sent=$(sed -n 's/.*: \([0-9]*\) faces frames and \([0-9]*\) status frames sent.*/\1 \2/p' "$T/r1.log")
fs=${sent% *}; ss=${sent#* }
echo "# box: $(grep 'faces frames and' "$T/r1.log" | sed 's/^I //')"
echo "# $(tail -1 "$T/d1.out")"
check "run --serial exits 0" '[ $rc -eq 0 ]'
check "the box sent faces frames (${fs:-0}) and status frames (${ss:-0})" '[ "${fs:-0}" -ge 60 ] && [ "${ss:-0}" -ge 2 ]'
check "display decoded every faces frame" '[ "$(num faces "$T/d1.out")" = "$fs" ]'
check "display decoded every status frame (the last one says the input ended)" '[ "$(num status "$T/d1.out")" = "$ss" ]'
check "clean line: no CRC/COBS/header error, no gap" '[ "$(num crc "$T/d1.out")" = 0 ] && [ "$(num cobs "$T/d1.out")" = 0 ] && [ "$(num bad "$T/d1.out")" = 0 ] && [ "$(num gaps "$T/d1.out")" = 0 ]'
vf=$(sed -n 's/.*total: t=[0-9.]*s depth [0-9]* ([0-9.]*\/s) video \([0-9]*\) .*/\1/p' "$T/r1.log")
# The output thread takes the newest result: on a loaded machine one can be overtaken by the next
# before it is read (the box sends the latest state, by design); the log counts those.
over=$(sed -n 's/.*output thread: [0-9]* results taken, \([0-9]*\) overtaken.*/\1/p' "$T/r1.log" | head -1)
check "one faces frame per processed video frame (${vf:-?} video frames, ${fs:-?} sent, ${over:-?} overtaken)" \
    '[ -n "${vf:-}" ] && [ -n "${over:-}" ] && [ "$vf" -eq $((fs + over)) ] && [ "$over" -le $((vf / 10)) ]'
faced=$(grep -c '^P 0101.\{12\}01' "$T/d1.out")
check "the tracked face arrives in most frames ($faced of $fs)" '[ "$faced" -ge $((fs * 3 / 4)) ]'
check "the display rendered the avatar to PNG" '[ -s "$T/avatar.png" ] && [ "$(num rendered "$T/d1.out")" -ge 1 ]'
kill "$P1" 2>/dev/null; sleep 0.3

# 2. Faults on the line: box -> pty pair -> relay (damages one frame in 4) -> pty pair -> display.
P2=$(pair box relay_in); P3=$(pair relay_out disp); PIDS="$PIDS $P2 $P3"
$AB display --port "$T/disp" --idle-ms 5000 --hex --no-render >"$T/d2.out" 2>"$T/d2.err" &
D2=$!; PIDS="$PIDS $D2"
$B/bench/fault_relay "$T/relay_in" "$T/relay_out" "$T/clean.log" --every 4 --seed 7 --idle-ms 4000 >"$T/relay.out" 2>"$T/relay.err" &
RL=$!; PIDS="$PIDS $RL"
sleep 0.3
$AB run --capture "$CAP" --serial "$T/box" >"$T/r2.log" 2>&1
wait $RL; wait $D2
echo "# $(cat "$T/relay.out")"
echo "# $(tail -1 "$T/d2.out")"
rf=$(num frames "$T/relay.out"); rd=$(num damaged "$T/relay.out")
acc=$(num frames "$T/d2.out")
errs=$(( $(num crc "$T/d2.out") + $(num cobs "$T/d2.out") + $(num bad "$T/d2.out") + $(num overlong "$T/d2.out") ))
wrong=$(awk 'NR == FNR { ok[$0] = 1; next } /^P / { if (!($0 in ok)) bad++ } END { print bad + 0 }' "$T/clean.log" "$T/d2.out")
check "the relay damaged frames (${rd:-0} of ${rf:-0})" '[ "${rd:-0}" -ge 5 ]'
check "the display counted the damage ($errs errors, $(num gaps "$T/d2.out") gaps, $(num lost "$T/d2.out") frames lost)" '[ "$errs" -ge 1 ] && [ "$(num lost "$T/d2.out")" -ge 1 ]'
check "no frame accepted that was not sent ($wrong wrong of $acc)" '[ "$wrong" -eq 0 ] && [ "$acc" -ge 1 ]'
check "resync at the next frame: accepted >= sent - 2 x damaged ($acc >= $rf - 2 x $rd)" '[ "$acc" -ge $((rf - 2 * rd)) ]'
check "every intact frame was accepted or lost to a neighbour's damage (accepted + lost <= sent)" '[ $((acc + $(num lost "$T/d2.out"))) -le "$rf" ]'
kill "$P2" "$P3" 2>/dev/null; sleep 0.3

# 3. Unplugged and plugged in again (USB-CDC): the pty pair vanishes for 2 s mid-run; the box
#    closes the port, counts what it could not send and reopens it; the display follows.
LONG=$B/test-data/loop-310.pcap
[ -s "$LONG" ] || LONG=$CAP
P4=$(pair box disp)
$AB display --port "$T/disp" --until-end --idle-ms 9000 --no-render >"$T/d3.out" 2>"$T/d3.err" &
D3=$!; PIDS="$PIDS $D3"
$AB run --capture "$LONG" --serial "$T/box" >"$T/r3.log" 2>&1 &
R3=$!; PIDS="$PIDS $R3"
# unplug two seconds into the stream (start-up takes longer on a loaded machine)
i=0; while ! grep -q "run: t=[2-9]\.[0-9]s" "$T/r3.log" 2>/dev/null && [ $i -lt 300 ]; do sleep 0.1; i=$((i + 1)); done
kill "$P4"; sleep 2
P5=$(pair box disp); PIDS="$PIDS $P5"
wait $R3; wait $D3
echo "# box: $(grep 'faces frames and' "$T/r3.log" | sed 's/^I //')"
echo "# $(tail -1 "$T/d3.out")"
reopens=$(sed -n 's/.* \([0-9]*\) reopens.*/\1/p' "$T/r3.log")
closed=$(sed -n 's/.*busy, \([0-9]*\) while it was closed.*/\1/p' "$T/r3.log")
check "the box reopened the line (${reopens:-0}) after frames it could not send (${closed:-0})" '[ "${reopens:-0}" -ge 1 ] && [ "${closed:-0}" -ge 1 ]'
check "the display got frames after the replug (status sensor gone at the end)" 'grep -q "open again" "$T/d3.err" && [ "$(num status "$T/d3.out")" -ge 1 ]'
kill "$P5" 2>/dev/null

# 4. Too much for the line: refused with a message naming the settings.
$AB run --capture "$CAP" --serial "$T/nowhere" --set serial.baud=115200 --set serial.arkit=true --set faces.max_faces=4 >"$T/r4.log" 2>&1
rc=$?
check "4 faces with ARKit at 115200 baud is refused (exit $rc)" '[ $rc -ne 0 ] && grep -q "\[serial\] baud = 115200" "$T/r4.log" && grep -q "faces.max_faces = 4" "$T/r4.log" && grep -q "serial.arkit" "$T/r4.log"'
grep '\[serial\]' "$T/r4.log" | head -1 | sed 's/^/# /'
$AB run --capture "$CAP" --serial "$T/nowhere" --set serial.baud=100000 >"$T/r5.log" 2>&1
rc=$?
check "a baud rate termios does not have is refused (exit $rc)" '[ $rc -ne 0 ] && grep -q "\[serial\] baud = 100000" "$T/r5.log"'

# 5. The portable decoder needs nothing from a libc.
O=$B/obj/tests/out/portable/proto_portable.o
if [ -f "$O" ] && command -v nm >/dev/null; then
    und=$(nm -u "$O" | wc -l)
    check "portable decoder object: no undefined symbols ($und)" '[ "$und" -eq 0 ]'
else
    echo "skip - portable decoder symbols: $O or nm missing"
fi
