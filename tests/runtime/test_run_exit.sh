#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_run_exit.sh — exit statuses of `avatarbox run` for a supervisor (README "Exit statuses"):
# 0 for the end of a replay, --frames reached and SIGTERM; 3 (sensor lost) when the Kinect leaves
# mid-stream (a synthesised capture with an unplug) and does not come back (at once with
# kinect.reconnect_timeout_s = 0, after it otherwise: the capture ends while it is away); 1 for a start that fails and for a live Kinect
# that stops sending frames (the shim preloaded by hand, so the app believes it is a real device);
# 2 for usage and settings errors. Prints ok/not ok/skip lines.
B=${B:-build}
bin=$B/avatarbox
shim=$B/libusb-replay.so
tmp=$(mktemp -d /tmp/avb_exit.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
pass() { echo "ok - $1"; }
fail() { echo "not ok - $1"; shift; for l in "$@"; do echo "#   $l"; done; }
for f in "$bin" "$shim"; do [ -e "$f" ] || { echo "skip - run_exit: $f is not built"; exit 0; }; done

# Two small captures from blank frames: 12 frames, and the same with the device leaving at frame 6.
mkdir -p "$tmp/d" "$tmp/v"
head -c 422400 /dev/zero >"$tmp/d/a.raw"
head -c 307200 /dev/zero >"$tmp/v/a.raw"
"$bin" synth "$tmp/ok.pcap" --depth "$tmp/d" --bayer "$tmp/v" --frames 12 >"$tmp/synth.out" 2>&1 &&
"$bin" synth "$tmp/unplug.pcap" --depth "$tmp/d" --bayer "$tmp/v" --frames 12 --unplug 6 >>"$tmp/synth.out" 2>&1 ||
    { fail "run_exit_captures" "$(cat "$tmp/synth.out")"; exit 1; }
quick="--set faces.enabled=false --set run.idle_timeout_ms=500"

# expect NAME STATUS LOG_PATTERN -- command...
expect() {
    name=$1; want=$2; pat=$3; shift 4
    "$@" >"$tmp/$name.out" 2>&1
    rc=$?
    if [ $rc -eq "$want" ] && grep -q -- "$pat" "$tmp/$name.out"; then pass "$name (exit $rc: $(grep -o -- "$pat.*" "$tmp/$name.out" | head -1))"
    else fail "$name" "exit status $rc, expected $want with '$pat'" "$(tail -6 "$tmp/$name.out")"; fi
}
expect run_exit_replay_end_0 0 "exit status 0: the replay ended" -- "$bin" run --capture "$tmp/ok.pcap" $quick
expect run_exit_frames_0 0 "exit status 0: frame count reached" -- "$bin" run --capture "$tmp/ok.pcap" $quick --frames 5
expect run_exit_device_left_3 3 "exit status 3: sensor lost: the Kinect left" -- "$bin" run --capture "$tmp/unplug.pcap" $quick \
    --set kinect.reconnect_timeout_s=0
# hot-plug recovery on, but the capture ends while the device is away: gone for good after the timeout
expect run_exit_device_not_back_3 3 "did not come back within 1 s" -- "$bin" run --capture "$tmp/unplug.pcap" $quick \
    --set kinect.reconnect_timeout_s=1
# a "live" Kinect that goes quiet: the shim under a run with source = kinect
expect run_exit_live_kinect_silent_1 1 "exit status 1: failed: the Kinect stopped sending frames" -- \
    env LD_PRELOAD="$shim" AVATARBOX_REPLAY="$tmp/ok.pcap" "$bin" run --kinect $quick
expect run_exit_missing_capture_1 1 "exit status 1\|nope.pcap" -- "$bin" run --capture "$tmp/nope.pcap" $quick
expect run_exit_bad_setting_2 2 "run.idle_timeout_ms\|idle_timeout_ms" -- "$bin" run --capture "$tmp/ok.pcap" --set run.idle_timeout_ms=-4
expect run_exit_usage_2 2 "usage: avatarbox run" -- "$bin" run --no-such-option

# SIGTERM while frames flow (the replay looped so it cannot end first) -> 0
AVATARBOX_REPLAY_LOOP=1 "$bin" run --capture "$tmp/ok.pcap" --set faces.enabled=false --set run.idle_timeout_ms=0 >"$tmp/term.out" 2>&1 &
p=$!
i=0; while ! grep -q '^I run: t=' "$tmp/term.out" && [ $i -lt 200 ]; do sleep 0.1; i=$((i + 1)); done
kill -TERM $p
wait $p; rc=$?
if [ $rc -eq 0 ] && grep -q "exit status 0: stopped by a signal" "$tmp/term.out"; then pass "run_exit_sigterm_0"
else fail "run_exit_sigterm_0" "exit status $rc" "$(tail -5 "$tmp/term.out")"; fi
exit 0
