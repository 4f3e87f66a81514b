#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_run_hotplug.sh — hot-plug recovery of `avatarbox run` over the replay shim (docs/deploy.md,
# "Hot-plug"; docs/replay.md, "Hot-plug"):
#  1. 100 unplug/replug cycles in a row (`avatarbox synth --hotplug 100`, paced 4x): the box stays up,
#     reconnects every time, ends with exit status 0 at the end of the capture; open fds and
#     anonymous memory are the same after the 100th reconnect as after the first; the reconnect
#     time of each cycle (the device listed again -> first frame) is printed with its max and
#     median (asserted only against a generous 10 s: the machine is shared).
#  2. Two departures of 1.5 s with the display line, the statistics line and a fake service
#     manager: status frames say sensor = lost (fault bit 0) while away and streaming after, the
#     statistics line says "sensor lost for", WATCHDOG=1 stops from "sensor lost" to "sensor back"
#     (WATCHDOG_USEC extended meanwhile) and resumes after; VMC gets the no-face bundle once a
#     second while away (oscdump, when liblo-tools is installed).
#  3. The reopen refused with EBUSY twice, ENOMEM and EIO at the stream start: each named in the
#     log (the holder's fuser command, the usbfs limit file), retried, then streaming again.
#  4. `avatarbox record` across a departure: its recording carries the hot-plug records and
#     replays with the same reconnect and frame count.
# Prints ok/not ok/skip lines and the figures as '#' lines.
B=${B:-build}
bin=$B/avatarbox
listen=$B/tests/runtime/sdn_listen
tmp=$(mktemp -d /tmp/avb_hotplug.XXXXXX)
pids=""
cleanup() { for p in $pids; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT
pass() { echo "ok - $1"; }
fail() { echo "not ok - $1"; shift; for l in "$@"; do echo "#   $l"; done; }
for f in "$bin" "$B/libusb-replay.so" "$listen"; do
    [ -e "$f" ] || { echo "skip - run_hotplug: $f is not built (make test builds it)"; exit 0; }
done

mkdir -p "$tmp/d" "$tmp/v"
head -c 422400 /dev/zero >"$tmp/d/a.raw"
head -c 307200 /dev/zero >"$tmp/v/a.raw"
quick="--set faces.enabled=false"

# ---- 1. 100 cycles
N=100; GAP_MS=100; SPEED=4
"$bin" synth "$tmp/h100.pcap" --depth "$tmp/d" --bayer "$tmp/v" --frames $((2 * N + 1)) --hotplug $N \
    --hotplug-gap $GAP_MS --faults /dev/null >"$tmp/synth.out" 2>&1 || { fail "run_hotplug_capture" "$(cat "$tmp/synth.out")"; exit 1; }
echo "# $(cat "$tmp/synth.out")"
AVATARBOX_REPLAY_SPEED=$SPEED "$bin" run --capture "$tmp/h100.pcap" $quick --set run.idle_timeout_ms=2000 \
    --set kinect.reconnect_timeout_s=10 >"$tmp/r100.log" 2>&1 &
ap=$!; pids="$pids $ap"
sample() { # fds anon_kB rss_kB of the process
    echo "$(ls /proc/$ap/fd 2>/dev/null | wc -l) $(sed -n 's/^RssAnon:[[:space:]]*\([0-9]*\) kB/\1/p' /proc/$ap/status 2>/dev/null)" \
         "$(sed -n 's/^VmRSS:[[:space:]]*\([0-9]*\) kB/\1/p' /proc/$ap/status 2>/dev/null)"
}
before=""; after=""; i=0
while kill -0 $ap 2>/dev/null && [ $i -lt 1200 ]; do   # at most 60 s
    n=$(grep -c 'sensor back: first frame' "$tmp/r100.log")
    [ -z "$before" ] && [ "$n" -ge 1 ] && before=$(sample)
    [ -z "$after" ] && [ "$n" -ge $N ] && { after=$(sample); break; }
    sleep 0.05; i=$((i + 1))
done
wait $ap; rc=$?
pids=""
backs=$(grep -c 'sensor back: first frame' "$tmp/r100.log")
losts=$(grep -c 'W run: sensor lost: the Kinect left' "$tmp/r100.log")
if [ $rc -eq 0 ] && [ "$backs" -eq $N ] && [ "$losts" -eq $N ] && grep -q "exit status 0: the replay ended" "$tmp/r100.log" &&
   ! grep -q "free(): \|Segmentation\|Aborted\|AddressSanitizer" "$tmp/r100.log"; then
    pass "run_hotplug_100_cycles ($losts departures, $backs reconnects, exit 0 at the end of the capture)"
else
    fail "run_hotplug_100_cycles" "exit $rc, $losts departures, $backs reconnects of $N" "$(grep -v '^[DI] ' "$tmp/r100.log" | tail -6)"
fi
# reconnect time of cycle i: (left -> first frame) - the time the shim keeps the device away (GAP/SPEED)
sed -n 's/.*sensor back: first frame [0-9]* ms after the reconnect, \([0-9.]*\) s after the Kinect left/\1/p' "$tmp/r100.log" |
    awk -v g=$GAP_MS -v sp=$SPEED '{ r = $1 - g / 1000 / sp; if (r < 0) r = 0; printf "%.3f\n", r }' >"$tmp/times"
echo "# reconnect time per cycle (s, device listed again -> first frame): $(tr '\n' ' ' <"$tmp/times")"
stats=$(sort -n "$tmp/times" | awk '{ a[NR] = $1 } END { if (NR) printf "%.3f %.3f %d", a[NR], a[int((NR + 1) / 2)], NR }')
mx=${stats%% *}; rest=${stats#* }; med=${rest%% *}
echo "# reconnect over $backs cycles: max $mx s, median $med s (target <= 2 s; asserted <= 10 s, the machine is shared)"
if [ -n "$mx" ] && awk -v m="$mx" 'BEGIN { exit !(m <= 10) }'; then pass "run_hotplug_reconnect_time (max $mx s, median $med s)"
else fail "run_hotplug_reconnect_time" "max '${mx}' s"; fi
set -- $before; fd0=${1:-0}; anon0=${2:-0}; rss0=${3:-0}
set -- $after; fd1=${1:-x}; anon1=${2:-0}; rss1=${3:-0}
echo "# after reconnect 1: $fd0 fds, RssAnon $anon0 kB, VmRSS $rss0 kB; after reconnect $N: $fd1 fds, RssAnon $anon1 kB, VmRSS $rss1 kB (VmRSS includes the capture's mapped pages)"
if [ -n "$before" ] && [ -n "$after" ] && [ "$fd0" = "$fd1" ] && [ $((anon1 - anon0)) -le 1024 ]; then
    pass "run_hotplug_no_leak (fds $fd0 -> $fd1, RssAnon $anon0 -> $anon1 kB)"
else
    fail "run_hotplug_no_leak" "before '$before' after '$after' (fds, RssAnon kB, VmRSS kB)"
fi

# ---- 2. serial line, statistics line and watchdog while the sensor is away
"$bin" synth "$tmp/h2.pcap" --depth "$tmp/d" --bayer "$tmp/v" --frames 60 --replug 20:1500 --replug 40:1500 \
    --faults /dev/null >"$tmp/synth2.out" 2>&1 || { fail "run_hotplug_capture_2" "$(cat "$tmp/synth2.out")"; exit 1; }
have_socat=0; command -v socat >/dev/null && have_socat=1
serial_opt=""
if [ $have_socat -eq 1 ]; then
    socat pty,raw,echo=0,link="$tmp/box" pty,raw,echo=0,link="$tmp/disp" >/dev/null 2>&1 &
    sp=$!; pids="$pids $sp"
    i=0; while { [ ! -e "$tmp/box" ] || [ ! -e "$tmp/disp" ]; } && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
    "$bin" display --port "$tmp/disp" --until-end --idle-ms 15000 --dump --no-render >"$tmp/disp.out" 2>"$tmp/disp.err" &
    dp=$!; pids="$pids $dp"
    serial_opt="--serial $tmp/box"
    sleep 0.3
fi
vmc_opt=""
if command -v oscdump >/dev/null; then
    port=$((40000 + $$ % 20000))
    oscdump -L "$port" >"$tmp/osc.txt" 2>"$tmp/osc.err" &
    op=$!; pids="$pids $op"
    vmc_opt="--vmc 127.0.0.1:$port"
fi
sock=$tmp/notify.sock
"$listen" "$sock" "$tmp/msgs" 2>"$tmp/listen.err" &
lp=$!; pids="$pids $lp"
i=0; while [ ! -s "$tmp/msgs" ] && [ $i -lt 100 ]; do sleep 0.05; i=$((i + 1)); done
NOTIFY_SOCKET=$sock WATCHDOG_USEC=400000 sh -c 'WATCHDOG_PID=$$ exec "$@"' sh \
    "$bin" run --capture "$tmp/h2.pcap" $quick $serial_opt $vmc_opt --set run.idle_timeout_ms=1500 --set run.stats_interval_ms=250 \
    --set watchdog.window_ms=300 >"$tmp/r2.log" 2>&1
rc=$?
[ $have_socat -eq 1 ] && { wait $dp 2>/dev/null; kill $sp 2>/dev/null; }
sleep 0.2; kill $lp 2>/dev/null; wait $lp 2>/dev/null
pids=""
nlost=$(grep -c 'W run: sensor lost: the Kinect left' "$tmp/r2.log")
nback=$(grep -c 'sensor back: first frame' "$tmp/r2.log")
[ $rc -eq 0 ] && [ "$nlost" -eq 2 ] && [ "$nback" -eq 2 ] && pass "run_hotplug_two_departures (exit 0, 2 lost, 2 back)" ||
    fail "run_hotplug_two_departures" "exit $rc, lost $nlost, back $nback" "$(grep -v '^[DI] ' "$tmp/r2.log" | tail -5)"
statline=$(grep -m1 '| sensor lost for' "$tmp/r2.log")
[ -n "$statline" ] && pass "run_hotplug_stats_line (${statline##*| })" || fail "run_hotplug_stats_line" "no '| sensor lost for' line"

if [ $have_socat -eq 1 ]; then
    lostf=$(grep -c '^S .*sensor=lost' "$tmp/disp.out")
    lostbit=$(grep '^S .*sensor=lost' "$tmp/disp.out" | grep -c 'faults=0x[0-9a-f]*[13579bdf] ')
    after_stream=$(awk '/^S .*sensor=lost/ { l = 1 } l && /^S .*sensor=streaming/ { n++; l = 0 } END { print n + 0 }' "$tmp/disp.out")
    if [ "$lostf" -ge 2 ] && [ "$lostbit" -eq "$lostf" ] && [ "$after_stream" -ge 2 ]; then
        pass "run_hotplug_serial_sensor_lost ($lostf status frames with sensor=lost and fault bit 0, streaming again after each departure)"
    else
        fail "run_hotplug_serial_sensor_lost" "lost frames $lostf (with bit 0: $lostbit), streaming after a loss $after_stream" \
             "$(grep '^S ' "$tmp/disp.out" | tail -8)"
    fi
else
    echo "skip - run_hotplug_serial_sensor_lost: socat not installed"
fi

# VMC: one bundle per processed frame, plus the no-face bundle (tracking 0) once a second while away
if [ -n "$vmc_opt" ]; then
    sleep 0.3; kill $op 2>/dev/null; wait $op 2>/dev/null
    oks=$(grep -c '/VMC/Ext/OK iiii 1 3 0 0' "$tmp/osc.txt")
    vf=$(sed -n 's/^I run: total: t=[0-9.]*s depth [0-9]* ([0-9.]*\/s) video \([0-9]*\) .*/\1/p' "$tmp/r2.log")
    extra=$((oks - ${vf:-0}))
    [ "$extra" -ge 2 ] && pass "run_hotplug_vmc_relaxes_while_away ($oks no-face /VMC/Ext/OK for $vf frames: $extra sent while the sensor was lost)" ||
        fail "run_hotplug_vmc_relaxes_while_away" "$oks /VMC/Ext/OK with tracking 0, $vf video frames"
else
    echo "skip - run_hotplug_vmc_relaxes_while_away: oscdump (liblo-tools) not installed"
fi

# watchdog: no WATCHDOG=1 between "STATUS=sensor lost" and the next "STATUS=sensor back"; pings after
awk -F'\t' 'NR > 1 { print }' "$tmp/msgs" >"$tmp/m"
wd=$(awk -F'\t' '
    $2 ~ /^STATUS=sensor lost/ { away = 1; t0 = $1; n_lost++ }
    $2 ~ /^STATUS=sensor back/ { if (away) { gap = $1 - t0; if (gap > mx) mx = gap } away = 0; back = 1; resumed_after = 0 }
    $2 == "WATCHDOG=1" { if (away) bad++; else if (back) resumed_after++; if (away == 0 && back) resumed++ }
    $2 ~ /^WATCHDOG_USEC=/ { ext++ }
    END { printf "%d %d %d %d %.0f", n_lost, bad, resumed, ext, mx }' "$tmp/m")
set -- $wd
if [ "$1" -eq 2 ] && [ "$2" -eq 0 ] && [ "$3" -ge 2 ] && [ "$4" -ge 4 ]; then
    pass "run_hotplug_watchdog_pings_stop_while_away ($1 departures, 0 pings while away (up to $5 ms), $3 pings after the returns, WATCHDOG_USEC sent $4 times)"
else
    fail "run_hotplug_watchdog_pings_stop_while_away" "departures $1, pings while away $2, pings after a return $3, WATCHDOG_USEC $4" \
         "$(grep -v 'STATUS=t=' "$tmp/m" | tail -12)"
fi

# ---- 3. the reopen fails the ways a real one can, then succeeds: interface busy (a previous process
# still holds it), usbfs ENOMEM at the stream start, a failed iso submit (AVATARBOX_REPLAY_REOPEN)
"$bin" synth "$tmp/h1.pcap" --depth "$tmp/d" --bayer "$tmp/v" --frames 9 --replug 4:200 --faults /dev/null >/dev/null 2>&1
AVATARBOX_REPLAY_REOPEN=busy:2,nomem:1,submit:1 "$bin" run --capture "$tmp/h1.pcap" $quick --set run.idle_timeout_ms=800 \
    >"$tmp/r3.log" 2>&1
rc=$?
if [ $rc -eq 0 ] && grep -q 'interface 0 busy: another process holds the Kinect.*fuser -v /dev/bus/usb/' "$tmp/r3.log" &&
   grep -q 'refused with ENOMEM: the usbfs memory limit /sys/module/usbcore/parameters/usbfs_memory_mb' "$tmp/r3.log" &&
   grep -q 'isochronous submit at stream start on ep 0x8[12] failed: EIO' "$tmp/r3.log" &&
   grep -q 'sensor back: first frame' "$tmp/r3.log"; then
    pass "run_hotplug_reopen_busy_nomem_submit_retried ($(grep -c 'reconnect attempt' "$tmp/r3.log") failed attempts named, then back: $(sed -n 's/.*sensor back: the Kinect streams again \(.*\)/\1/p' "$tmp/r3.log"))"
else
    fail "run_hotplug_reopen_busy_nomem_submit_retried" "exit $rc" "$(grep -v '^[DI] ' "$tmp/r3.log" | tail -8)"
fi

# ---- 4. recording across a departure: `avatarbox record` goes on over the reconnect and writes the
# hot-plug records, so its recording replays with the same departure and return
"$bin" record "$tmp/rec.pcap" --capture "$tmp/h1.pcap" --frames 200 --set run.idle_timeout_ms=800 >"$tmp/rec.log" 2>&1
rc=$?
nrec=$(grep -c 'sensor back: first frame' "$tmp/rec.log")
"$bin" run --capture "$tmp/rec.pcap" $quick --set run.idle_timeout_ms=800 >"$tmp/r4.log" 2>&1
rc4=$?
nrep=$(grep -c 'sensor back: first frame' "$tmp/r4.log")
f_rec=$(sed -n 's/^avatarbox record: \([0-9]*\) depth.*/\1/p' "$tmp/rec.log")
f_rep=$(sed -n 's/^I run: total: t=[0-9.]*s depth \([0-9]*\) .*/\1/p' "$tmp/r4.log")
if [ $rc -eq 0 ] && [ $rc4 -eq 0 ] && [ "$nrec" -eq 1 ] && [ "$nrep" -eq 1 ] && [ -n "$f_rec" ] && [ "$f_rec" = "$f_rep" ]; then
    pass "run_hotplug_record_replay (recorded $f_rec depth frames across a reconnect; the recording replays them with 1 reconnect)"
else
    fail "run_hotplug_record_replay" "record exit $rc ($nrec reconnects, ${f_rec:-?} frames), replay exit $rc4 ($nrep reconnects, ${f_rep:-?} frames)" \
         "$(grep -v '^[DI] ' "$tmp/r4.log" | tail -4)"
fi
exit 0
