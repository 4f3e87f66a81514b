#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_run_notify.sh — `avatarbox run` on the default capture under a fake service manager
# (build/tests/runtime/sdn_listen on a unix datagram socket as $NOTIFY_SOCKET, WATCHDOG_USEC = 2 s,
# WATCHDOG_PID = the process): STATUS=starting, READY=1 before any ping, WATCHDOG=1 while frames
# flow with no gap reaching WATCHDOG_USEC, the pings stop once the replay has ended (the process is
# kept alive: run.idle_timeout_ms = 0) with one STATUS naming why, and SIGTERM gives STOPPING=1 and
# exit status 0. Prints ok/not ok/skip lines.
B=${B:-build}
bin=$B/avatarbox
listen=$B/tests/runtime/sdn_listen
cap=$B/default-capture.pcap
tmp=$(mktemp -d /tmp/avb_notify.XXXXXX)
lp=""; ap=""
cleanup() { [ -n "$ap" ] && kill "$ap" 2>/dev/null; [ -n "$lp" ] && kill "$lp" 2>/dev/null; wait 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT
pass() { echo "ok - $1"; }
fail() { echo "not ok - $1"; shift; for l in "$@"; do echo "#   $l"; done; }
for f in "$bin" "$listen" "$cap" "$B/libusb-replay.so"; do
    [ -e "$f" ] || { echo "skip - run_notify: $f is not built (make test builds it)"; exit 0; }
done

sock=$tmp/notify.sock
"$listen" "$sock" "$tmp/msgs" 2>"$tmp/listen.err" &
lp=$!
i=0; while [ ! -s "$tmp/msgs" ] && [ $i -lt 100 ]; do sleep 0.05; i=$((i + 1)); done
[ -s "$tmp/msgs" ] || { fail "run_notify_listener" "$(cat "$tmp/listen.err")"; exit 1; }

# WATCHDOG_PID must be the service's own pid: the shell execs avatarbox (which re-execs itself over
# the replay shim: exec keeps the pid).
NOTIFY_SOCKET=$sock WATCHDOG_USEC=2000000 sh -c 'WATCHDOG_PID=$$ exec "$@"' sh \
    "$bin" run --capture "$cap" --set run.idle_timeout_ms=0 --set faces.enabled=false \
    --set watchdog.window_ms=1000 >"$tmp/run.out" 2>&1 &
ap=$!
# wait for the replay to end (the gate reports it), at most 60 s
i=0; while ! grep -q 'STATUS=unhealthy' "$tmp/msgs" && [ $i -lt 600 ] && kill -0 $ap 2>/dev/null; do sleep 0.1; i=$((i + 1)); done
# the process stays alive after the end of the frames; the pings must stay away for 3 s more
sleep 3
alive=0; kill -0 $ap 2>/dev/null && alive=1
t_term=$(awk -F'\t' 'END { print $1 }' "$tmp/msgs")
kill -TERM $ap 2>/dev/null
wait $ap; rc=$?
ap=""
sleep 0.3
kill $lp 2>/dev/null; wait $lp 2>/dev/null; lp=""

awk -F'\t' 'NR > 1 { print }' "$tmp/msgs" >"$tmp/m"
first=$(sed -n '1p' "$tmp/m" | cut -f2)
case "$first" in STATUS=starting*) pass "run_notify_status_starting_first" ;;
    *) fail "run_notify_status_starting_first" "first datagram: '$first'" "$(head -5 "$tmp/m")" ;; esac

ready_line=$(grep -n 'READY=1' "$tmp/m" | head -1 | cut -d: -f1)
nready=$(grep -c 'READY=1' "$tmp/m")
ping1=$(grep -n '	WATCHDOG=1$' "$tmp/m" | head -1 | cut -d: -f1)
if [ "$nready" -eq 1 ] && [ -n "$ping1" ] && [ "$ready_line" -lt "$ping1" ]; then
    pass "run_notify_ready_once_before_pings ($(sed -n "${ready_line}p" "$tmp/m" | cut -f1) ms after start)"
else
    fail "run_notify_ready_once_before_pings" "READY=1 x$nready at line $ready_line, first ping at line $ping1" "$(head -8 "$tmp/m")"
fi

# pings while frames flow: every ~1 s (half of WATCHDOG_USEC), never a gap of 2 s or more
down_line=$(grep -n 'STATUS=unhealthy' "$tmp/m" | head -1 | cut -d: -f1)
pings=$(awk -F'\t' -v d="${down_line:-999999}" 'NR < d && $2 == "WATCHDOG=1"' "$tmp/m" | wc -l)
gaps=$(awk -F'\t' '$2 == "WATCHDOG=1" { if (n++) { g = $1 - p; if (g > mx) mx = g; if (!mn || g < mn) mn = g } p = $1 }
                   END { printf "%.0f %.0f", mn, mx }' "$tmp/m")
gmin=${gaps% *}; gmax=${gaps#* }
if [ "$pings" -ge 3 ] && [ "${gmax:-99999}" -lt 2000 ] && [ "${gmin:-0}" -ge 900 ]; then
    pass "run_notify_watchdog_pings_while_frames_flow ($pings pings, gaps $gmin..$gmax ms, WATCHDOG_USEC 2000 ms)"
else
    fail "run_notify_watchdog_pings_while_frames_flow" "pings $pings, gaps ${gmin}..${gmax} ms" "$(cat "$tmp/m" | head -30)"
fi

# after the replay ended: one STATUS naming it, no ping after it, the process still alive for 3 s
late=$(awk -F'\t' -v d="${down_line:-999999}" 'NR > d && $2 == "WATCHDOG=1"' "$tmp/m" | wc -l)
t_down=$(sed -n "${down_line:-1}p" "$tmp/m" | cut -f1)
t_lastping=$(awk -F'\t' '$2 == "WATCHDOG=1" { t = $1 } END { print t }' "$tmp/m")
quiet=$(awk -v a="$t_term" -v b="$t_lastping" 'BEGIN { printf "%.0f", a - b }')
if [ -n "$down_line" ] && [ "$late" -eq 0 ] && [ "$alive" -eq 1 ] && [ "$quiet" -ge 3000 ]; then
    pass "run_notify_pings_stop_when_frames_stop ($(sed -n "${down_line}p" "$tmp/m" | cut -f2) at $t_down ms; no ping for $quiet ms while alive)"
else
    fail "run_notify_pings_stop_when_frames_stop" "unhealthy line ${down_line:-none}, pings after it $late, alive $alive, quiet ${quiet} ms" \
         "$(tail -8 "$tmp/m")"
fi

last=$(tail -1 "$tmp/m" | cut -f2)
case "$last" in "STOPPING=1|STATUS=stopped by a signal")
    [ $rc -eq 0 ] && pass "run_notify_sigterm_stopping_exit_0" || fail "run_notify_sigterm_stopping_exit_0" "exit status $rc" "$(tail -4 "$tmp/run.out")" ;;
*) fail "run_notify_sigterm_stopping_exit_0" "last datagram '$last', exit status $rc" "$(tail -4 "$tmp/run.out")" ;;
esac
frames=$(sed -n 's/^I run: total: t=[0-9.]*s depth \([0-9]*\) .*/\1/p' "$tmp/run.out")
echo "# depth frames $frames; $(grep -c . "$tmp/m") datagrams"
exit 0
