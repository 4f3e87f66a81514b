#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_run_exit.sh — exit statuses of `avatarbox run` for a supervisor (README "Exit statuses"):
# 0 for the end of a replay, --frames reached and SIGTERM; 3 (sensor lost) when the Kinect leaves
# mid-stream (a synthesised capture with an unplug) and does not come back (at once with
# kinect.reconnect_timeout_s = 0, after it otherwise: the capture ends while it is away); 1 for a start that fails and for a live Kinect
# that stops sending frames (the shim preloaded by hand, so the app believes it is a real device);
# 2 for usage and settings errors. Prints ok/not ok/skip lines.
. tests/support/fixture.sh
tfx_need run_exit "$AB" "$SHIM"
tfx_begin exit

# Two small captures from blank frames: 12 frames, and the same with the device leaving at frame 6.
mkdir -p "$T/d" "$T/v"
head -c 422400 /dev/zero >"$T/d/a.raw"
head -c 307200 /dev/zero >"$T/v/a.raw"
"$AB" synth "$T/ok.pcap" --depth "$T/d" --bayer "$T/v" --frames 12 >"$T/synth.out" 2>&1 &&
"$AB" synth "$T/unplug.pcap" --depth "$T/d" --bayer "$T/v" --frames 12 --unplug 6 >>"$T/synth.out" 2>&1 ||
    { fail "run_exit_captures" "$(cat "$T/synth.out")"; exit 1; }
quick="--set faces.enabled=false --set run.idle_timeout_ms=500"

# expect NAME STATUS LOG_PATTERN -- command...
expect() {
    name=$1; want=$2; pat=$3; shift 4
    "$@" >"$T/$name.out" 2>&1
    rc=$?
    if [ $rc -eq "$want" ] && grep -q -- "$pat" "$T/$name.out"; then pass "$name (exit $rc: $(grep -o -- "$pat.*" "$T/$name.out" | head -1))"
    else fail "$name" "exit status $rc, expected $want with '$pat'" "$(tail -6 "$T/$name.out")"; fi
}
expect run_exit_replay_end_0 0 "exit status 0: the replay ended" -- "$AB" run --capture "$T/ok.pcap" $quick
expect run_exit_frames_0 0 "exit status 0: frame count reached" -- "$AB" run --capture "$T/ok.pcap" $quick --frames 5
expect run_exit_device_left_3 3 "exit status 3: sensor lost: the Kinect left" -- "$AB" run --capture "$T/unplug.pcap" $quick \
    --set kinect.reconnect_timeout_s=0
# hot-plug recovery on, but the capture ends while the device is away: gone for good after the timeout
expect run_exit_device_not_back_3 3 "did not come back within 1 s" -- "$AB" run --capture "$T/unplug.pcap" $quick \
    --set kinect.reconnect_timeout_s=1
# a "live" Kinect that goes quiet: the shim under a run with source = kinect
expect run_exit_live_kinect_silent_1 1 "exit status 1: failed: the Kinect stopped sending frames" -- \
    env LD_PRELOAD="$SHIM" AVATARBOX_REPLAY="$T/ok.pcap" "$AB" run --kinect $quick
expect run_exit_missing_capture_1 1 "exit status 1\|nope.pcap" -- "$AB" run --capture "$T/nope.pcap" $quick
expect run_exit_bad_setting_2 2 "run.idle_timeout_ms\|idle_timeout_ms" -- "$AB" run --capture "$T/ok.pcap" --set run.idle_timeout_ms=-4
expect run_exit_usage_2 2 "usage: avatarbox run" -- "$AB" run --no-such-option

# SIGTERM while frames flow (the replay looped so it cannot end first) -> 0
AVATARBOX_REPLAY_LOOP=1 "$AB" run --capture "$T/ok.pcap" --set faces.enabled=false --set run.idle_timeout_ms=0 >"$T/term.out" 2>&1 &
p=$!
i=0; while ! grep -q '^I run: t=' "$T/term.out" && [ $i -lt 200 ]; do sleep 0.1; i=$((i + 1)); done
kill -TERM $p
wait $p; rc=$?
if [ $rc -eq 0 ] && grep -q "exit status 0: stopped by a signal" "$T/term.out"; then pass "run_exit_sigterm_0"
else fail "run_exit_sigterm_0" "exit status $rc" "$(tail -5 "$T/term.out")"; fi
exit 0
