#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_run_outputs_health.sh — the service watchdog needs outputs too: `avatarbox run --serial` into
# a line nobody reads (a socat pty pair whose far end is never read: the buffers fill, the box's
# writes stop completing) under the fake service manager. Frames still flow, so the pings that
# stop are the outputs' doing: the gate reports "unhealthy: no output frame" while the replay runs. The
# same run with a reader on the far end keeps pinging to the end of the replay. Prints ok/skip lines.
B=${B:-build}
bin=$B/avatarbox
listen=$B/tests/runtime/sdn_listen
cap=$B/default-capture.pcap
T=$(mktemp -d /tmp/avb_outhealth.XXXXXX)
pids=""
cleanup() { for p in $pids; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; rm -rf "$T"; }
trap cleanup EXIT
command -v socat >/dev/null || { echo "skip - outputs health: socat not installed"; exit 0; }
for f in "$bin" "$listen" "$cap" "$B/libusb-replay.so"; do
    [ -e "$f" ] || { echo "skip - outputs health: $f is not built"; exit 0; }
done
# The read case allows a longer window: on a loaded machine the reader (cat on the far pty) can be
# descheduled for a second, the pty fills and the box's writes stop completing for that long.
one() {   # one NAME READ(0|1) WINDOW_MS
    if [ "$2" = 1 ]; then
        socat PTY,link="$T/$1.box",raw,echo=0 PTY,link="$T/$1.far",raw,echo=0 2>/dev/null &
        pids="$pids $!"
        i=0; while [ ! -e "$T/$1.far" ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
        cat "$T/$1.far" >/dev/null 2>&1 & pids="$pids $!"
    fi
    "$listen" "$T/$1.sock" "$T/$1.msgs" 2>/dev/null &
    pids="$pids $!"
    i=0; while [ ! -s "$T/$1.msgs" ] && [ $i -lt 100 ]; do sleep 0.05; i=$((i + 1)); done
    NOTIFY_SOCKET=$T/$1.sock WATCHDOG_USEC=2000000 sh -c 'WATCHDOG_PID=$$ exec "$@"' sh \
        "$bin" run --capture "$cap" --serial "$T/$1.box" --set faces.enabled=false \
        --set watchdog.window_ms="$3" >"$T/$1.out" 2>&1
}
one dead 0 1000
one read 1 3000
echo "# absent display: $(grep -c 'WATCHDOG=1' "$T/dead.msgs") pings; $(grep -m1 'unhealthy' "$T/dead.msgs" | cut -f2)"
echo "# display read: $(grep -c 'WATCHDOG=1' "$T/read.msgs") pings; $(grep -m1 'unhealthy' "$T/read.msgs" | cut -f2)"
frames=$(grep 'total:' "$T/dead.out" | awk '{ for (i = 1; i < NF; i++) if ($i == "video") { print $(i + 1) + 0; exit } }')
if [ "${frames:-0}" -gt 100 ] && [ "$(grep -c 'WATCHDOG=1' "$T/dead.msgs")" -eq 0 ] && ! grep -q 'READY=1' "$T/dead.msgs"; then
    echo "ok - frames flow ($frames) but nothing goes out: no READY=1 and no watchdog ping"
else echo "not ok - an absent display did not hold the pings back ($frames frames)"; sed 's/^/#   /' "$T/dead.msgs" | tail -8; fi
if ! grep -q 'STATUS=unhealthy: no output frame' "$T/read.msgs" && [ "$(grep -c 'WATCHDOG=1' "$T/read.msgs")" -ge 5 ]; then
    echo "ok - with a reader the outputs keep the gate healthy to the end of the replay"
else echo "not ok - with a reader the gate went unhealthy on the outputs"; sed 's/^/#   /' "$T/read.msgs" | tail -8; fi
