#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_synth_cli.sh — `avatarbox synth` end to end: real webnect frames to a capture that capinfos
# and tshark read, the fault sidecar, frame directories, the unplug summary, and clear errors
# (exit 1 naming the file for bad frames, exit 2 for bad options). Prints ok/not ok/skip lines.
. tests/support/fixture.sh
data=$DATA/kinect/webnect
tfx_need synth_cli "$AB"
tfx_begin synth_cli

# 1. real frames, faults, sidecar, tool agreement
if [ -f "$data/depth.11bit.raw" ] && [ -f "$data/bayer.raw" ]; then
    out=$("$AB" synth "$T/w.pcap" --depth "$data/depth.11bit.raw" --bayer "$data/bayer.raw" \
          --frames 2 --bad-magic 2 --seed 3 2>"$T/err")
    rc=$?
    recs=$(echo "$out" | sed -n 's/^.*: \([0-9]*\) records;.*$/\1/p')
    ci=$(capinfos -c -M "$T/w.pcap" 2>/dev/null | sed -n 's/^Number of packets: *//p')
    lines=$(wc -l <"$T/w.pcap.faults")
    magic=$(grep -c '^bad_magic	' "$T/w.pcap.faults")
    if [ $rc -eq 0 ] && [ -n "$recs" ] && [ "$recs" = "$ci" ] && [ "$lines" -eq 3 ] && [ "$magic" -eq 2 ]; then
        pass "synth_cli_webnect_capinfos_and_sidecar"
    else
        fail "synth_cli_webnect_capinfos_and_sidecar" "rc=$rc records=$recs capinfos=$ci sidecar lines=$lines" "$(cat "$T/err")"
    fi
    n=$(tshark -r "$T/w.pcap" -Y "usb.transfer_type == 0 && usb.urb_type == 'C' && usb.iso.iso_len == 24" \
        -T fields -e usb.endpoint_address 2>/dev/null | sort -u)
    if [ "$n" = "0x81" ]; then pass "synth_cli_tshark_sees_short_bayer_packets"
    else fail "synth_cli_tshark_sees_short_bayer_packets" "got '$n'"; fi
else
    echo "skip - synth_cli_webnect_capinfos_and_sidecar: ../shared/data absent"
fi

# 2. directories of raw frames; the frame count defaults to the longest sequence
mkdir -p "$T/d" "$T/v"
head -c 422400 /dev/zero >"$T/d/a.raw"; head -c 422400 /dev/zero >"$T/d/b.raw"; head -c 422400 /dev/zero >"$T/d/c.raw"
head -c 307200 /dev/zero >"$T/v/a.raw"
out=$("$AB" synth "$T/dir.pcap" --depth "$T/d" --bayer "$T/v" --unplug 2 2>&1)
rc=$?
case "$out" in
    *"depth 2 frames"*"device unplugged"*) [ $rc -eq 0 ] && pass "synth_cli_directories_and_unplug" || fail "synth_cli_directories_and_unplug" "rc=$rc" "$out" ;;
    *) fail "synth_cli_directories_and_unplug" "rc=$rc" "$out" ;;
esac

# 3. errors
head -c 1000 /dev/zero >"$T/bad.raw"
err=$("$AB" synth "$T/e.pcap" --depth "$T/bad.raw" --bayer "$T/v/a.raw" 2>&1 >/dev/null)
rc=$?
case "$err" in
    *"$T/bad.raw: 1000 bytes: not a depth frame"*) [ $rc -eq 1 ] && pass "synth_cli_bad_frame_names_file" || fail "synth_cli_bad_frame_names_file" "rc=$rc" ;;
    *) fail "synth_cli_bad_frame_names_file" "rc=$rc" "$err" ;;
esac
err=$("$AB" synth "$T/e.pcap" --depth "$T/nope.pgm" --bayer "$T/v/a.raw" 2>&1 >/dev/null)
rc=$?
case "$err" in
    *"$T/nope.pgm"*) [ $rc -eq 1 ] && pass "synth_cli_missing_file_named" || fail "synth_cli_missing_file_named" "rc=$rc" ;;
    *) fail "synth_cli_missing_file_named" "rc=$rc" "$err" ;;
esac
bad_opts_ok=1
for args in "--model 9999" "--loss 2" "--burst x@1" "--unplug-status maybe"; do
    # shellcheck disable=SC2086
    "$AB" synth "$T/e.pcap" --depth "$T/d" --bayer "$T/v" $args >/dev/null 2>"$T/err"
    rc=$?
    if [ $rc -ne 2 ] || [ ! -s "$T/err" ]; then bad_opts_ok=0; echo "#   '$args' gave rc=$rc: $(cat "$T/err")"; fi
done
[ $bad_opts_ok -eq 1 ] && pass "synth_cli_bad_options_exit_2" || fail "synth_cli_bad_options_exit_2"
# 4. every fault asked for is written (random positions used to collide: 50 gave 49), a fault at
# a frame the capture never reaches is an error, and an existing output is kept unless --force
"$AB" synth "$T/f50.pcap" --depth "$T/d" --bayer "$T/v" --frames 3 --bad-magic 50 --truncate 50 >/dev/null 2>"$T/err"
rc=$?
n=$(tail -n +2 "$T/f50.pcap.faults" 2>/dev/null | wc -l)
[ $rc -eq 0 ] && [ "$n" -eq 100 ] && pass "synth_cli_every_fault_asked_for_is_written" ||
    fail "synth_cli_every_fault_asked_for_is_written" "rc=$rc, $n sidecar lines for 100 faults" "$(cat "$T/err")"
err=$("$AB" synth "$T/u.pcap" --depth "$T/d" --bayer "$T/v" --unplug 999 2>&1 >/dev/null)
rc=$?
case "$err" in
    *"unplug fault at depth frame 999, but the capture has 3 depth frames"*)
        [ $rc -eq 1 ] && [ ! -e "$T/u.pcap" ] && pass "synth_cli_fault_beyond_the_capture_is_an_error" ||
            fail "synth_cli_fault_beyond_the_capture_is_an_error" "rc=$rc" ;;
    *) fail "synth_cli_fault_beyond_the_capture_is_an_error" "rc=$rc" "$err" ;;
esac
sum=$(cksum <"$T/f50.pcap")
err=$("$AB" synth "$T/f50.pcap" --depth "$T/d" --bayer "$T/v" --frames 1 2>&1 >/dev/null)
rc=$?
case "$err" in
    *"f50.pcap exists, not overwritten (--force overwrites it)"*)
        [ $rc -eq 1 ] && [ "$(cksum <"$T/f50.pcap")" = "$sum" ] && pass "synth_cli_existing_output_kept" ||
            fail "synth_cli_existing_output_kept" "rc=$rc" ;;
    *) fail "synth_cli_existing_output_kept" "rc=$rc" "$err" ;;
esac
"$AB" synth "$T/f50.pcap" --depth "$T/d" --bayer "$T/v" --frames 1 --force >/dev/null 2>&1
rc=$?
left=$(ls "$T" | grep -c '\.tmp\.' || true)
[ $rc -eq 0 ] && [ "$(cksum <"$T/f50.pcap")" != "$sum" ] && [ "$left" -eq 0 ] && pass "synth_cli_force_overwrites" ||
    fail "synth_cli_force_overwrites" "rc=$rc, $left temporary files left"
# 5. hot-plug cycles: tshark and capinfos read the hot-plug records (one "left" and one "returned"
# per device and cycle, sidecar replug lines), and values out of range are errors naming the option
out=$("$AB" synth "$T/hp.pcap" --depth "$T/d" --bayer "$T/v" --frames 9 --hotplug 3 --hotplug-gap 200 2>&1)
rc=$?
recs=$(echo "$out" | sed -n 's/^.*: \([0-9]*\) records;.*$/\1/p')
ci=$(capinfos -c -M "$T/hp.pcap" 2>/dev/null | sed -n 's/^Number of packets: *//p')
nl=$(tshark -r "$T/hp.pcap" -Y 'usb.urb_id == 0x686f74706c75674c && usb.urb_status == -19' 2>/dev/null | wc -l)
nr=$(tshark -r "$T/hp.pcap" -Y 'usb.urb_id == 0x686f74706c756752 && usb.urb_status == 0' 2>/dev/null | wc -l)
ns=$(grep -c '^replug	' "$T/hp.pcap.faults")
if [ $rc -eq 0 ] && [ -n "$recs" ] && [ "$recs" = "$ci" ] && [ "$nl" -eq 9 ] && [ "$nr" -eq 9 ] && [ "$ns" -eq 3 ]; then
    pass "synth_cli_hotplug_records_read_by_tshark (3 cycles: $nl left, $nr returned records, $recs records = capinfos)"
else
    fail "synth_cli_hotplug_records_read_by_tshark" "rc=$rc records=$recs capinfos=$ci left=$nl returned=$nr sidecar=$ns" "$out"
fi
hp_ok=1
hp_err() { # ARGS... -- the message expected (exit 2)
    want=$1; shift
    "$AB" synth "$T/he.pcap" --force --depth "$T/d" --bayer "$T/v" --frames 9 "$@" >/dev/null 2>"$T/err"
    rc=$?
    if [ $rc -ne 2 ] || ! grep -q -- "$want" "$T/err"; then hp_ok=0; echo "#   '$*' gave rc=$rc: $(cat "$T/err")"; fi
}
hp_err "--replug 8:100: frame 8 is beyond the capture's 9 depth frames" --replug 8:100
hp_err "--replug 50:100: frame 50 is beyond" --replug 50:100
hp_err "--replug 3:0: gap 0 ms is out of range (1..600000 ms)" --replug 3:0
hp_err "--replug 3:700000: gap 700000 ms is out of range" --replug 3:700000
hp_err "--replug 2: the frames of --replug must increase (previous 5)" --replug 5 --replug 2
hp_err "--hotplug 5 needs at least 11 depth frames" --hotplug 5
hp_err "--hotplug 0: want 1..1000 cycles" --hotplug 0
hp_err "--hotplug-gap 0: want 1..600000 ms" --hotplug 2 --hotplug-gap 0
hp_err "--hotplug-gap needs --hotplug N" --hotplug-gap 10
hp_err "--hotplug and --replug exclude each other" --hotplug 2 --replug 3
hp_err "combine only with --loss, --seed and a final --unplug" --hotplug 2 --bad-magic 1
[ $hp_ok -eq 1 ] && pass "synth_cli_hotplug_errors_name_the_option (exit 2)" || fail "synth_cli_hotplug_errors_name_the_option"
exit 0
