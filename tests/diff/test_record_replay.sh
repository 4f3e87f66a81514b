#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_record_replay.sh — `avatarbox record` writes what usbmon would: tshark decodes the file, and
# the recorded capture replays to the same frames, through our driver and through libfreenect.
# The "device" is a replay of a synthesised capture (no Kinect here): record --capture SRC.
set -u
. tests/support/fixture.sh
PEER=$B/tests/replay/fn_peer
CMP=$B/tests/diff/fk_compare
tfx_begin rec
val() { sed -n "s/^$1 //p" "$2"; }

$AB synth "$T/src.pcap" --depth $B/default-scene --rgb $B/default-scene --frames 24 --faults /dev/null >/dev/null 2>&1
$AB record "$T/rec.pcap" --capture "$T/src.pcap" --frames 16 >"$T/rec.log" 2>&1
rc=$?
check "record exits 0 and writes a capture" '[ $rc -eq 0 ] && [ -s "$T/rec.pcap" ]'
sed 's/^/# /' "$T/rec.log" | tail -3

# tshark reads our file as usbmon (link type 220) and sees the three kinds of traffic.
tshark -r "$T/rec.pcap" -T fields -e usb.transfer_type -e usb.setup.bRequest -e usb.urb_type 2>/dev/null >"$T/fields"
ctl=$(grep -c '^0x02' "$T/fields"); iso=$(grep -c '^0x00' "$T/fields")
getdesc=$(awk '$1=="0x02" && $2=="6"' "$T/fields" | wc -l)
echo "# tshark: $(wc -l <"$T/fields") records, $ctl control, $iso isochronous, $getdesc GET_DESCRIPTOR"
check "tshark decodes the recording (control, iso and GET_DESCRIPTOR records present)" \
    '[ "$ctl" -gt 20 ] && [ "$iso" -gt 100 ] && [ "$getdesc" -ge 6 ]'
check "capinfos: encapsulation is USB with Linux mmapped header" \
    'capinfos "$T/rec.pcap" 2>/dev/null | grep -q "USB packets with Linux header and padding"'

# The recording replays to the frames the source replays to (matched by device timestamp).
$AB dump "$T/src.pcap" "$T/src.dump" --raw >/dev/null 2>&1
$AB dump "$T/rec.pcap" "$T/rec.dump" --raw >/dev/null 2>&1
$CMP "$T/rec.dump" "$T/src.dump" >"$T/ours.cmp" 2>&1
dm=$(val depth_matched "$T/ours.cmp"); di=$(val depth_identical "$T/ours.cmp")
bm=$(val bayer_matched "$T/ours.cmp"); bi=$(val bayer_identical "$T/ours.cmp")
echo "# ours on the recording vs ours on the source: $(tr '\n' ' ' <"$T/ours.cmp")"
check "the recorded capture replays to identical frames (>= 14 per stream)" \
    '[ "${dm:-0}" -ge 14 ] && [ "$di" -eq "$dm" ] && [ "${bm:-0}" -ge 14 ] && [ "$bi" -eq "$bm" ]'

# libfreenect enumerates and streams from our recording too.
AVATARBOX_REPLAY="$T/rec.pcap" AVATARBOX_REPLAY_SPEED=0 LD_PRELOAD="$SHIM" $PEER -n 12 -t 3 -v bayer "$T/lf" >"$T/lf.log" 2>&1
lf=$?
$CMP "$T/rec.dump" "$T/lf" >"$T/lf.cmp" 2>&1
dm=$(val depth_matched "$T/lf.cmp"); di=$(val depth_identical "$T/lf.cmp")
echo "# libfreenect on the recording: exit $lf, $(tr '\n' ' ' <"$T/lf.cmp")"
check "libfreenect streams our recording, frames identical to ours" '[ "$lf" -eq 0 ] && [ "${dm:-0}" -ge 12 ] && [ "$di" -eq "$dm" ]'

# A truncated recording (a crash while recording) replays up to its last intact record, with a
# warning naming the file, the record and its offset (it used to be refused whole).
head -c $(( $(wc -c <"$T/rec.pcap") * 3 / 4 )) "$T/rec.pcap" >"$T/cut.pcap"
$AB dump "$T/cut.pcap" "$T/cut.dump" --raw >"$T/cut.log" 2>&1
rc=$?
grep -q "cut.pcap: record [0-9]* at offset [0-9]*: truncated record" "$T/cut.log"
found=$?
cd_=$(ls "$T/cut.dump" 2>/dev/null | grep -c '^d-')
check "a truncated capture replays its intact part ($cd_ depth frames, exit $rc) with file, record and offset named" \
    '[ $found -eq 0 ] && [ $rc -eq 0 ] && [ "$cd_" -ge 8 ]'
sed 's/^/# /' "$T/cut.log" | grep -i "record" | head -2
# Recording never destroys what it would replace: without a device nothing is written (the file
# used to be truncated to its 24-byte header), an existing file needs --force, and
# `record X --capture X` keeps X intact unless forced (then X becomes the new recording).
cp "$T/rec.pcap" "$T/keep.pcap"
sum=$(cksum <"$T/keep.pcap")
$AB record "$T/keep.pcap" --frames 4 --set kinect.serial=NO-SUCH-KINECT --force >"$T/nodev.log" 2>&1
rc=$?
check "record with no device leaves an existing file intact (exit $rc)" \
    '[ $rc -ne 0 ] && [ "$(cksum <"$T/keep.pcap")" = "$sum" ] && grep -q "nothing recorded" "$T/nodev.log"'
$AB record "$T/keep.pcap" --capture "$T/keep.pcap" --frames 4 >"$T/self.log" 2>&1
rc=$?
check "record X --capture X is refused without --force, X intact" \
    '[ $rc -ne 0 ] && [ "$(cksum <"$T/keep.pcap")" = "$sum" ] && grep -q "exists, not overwritten" "$T/self.log"'
$AB record "$T/keep.pcap" --capture "$T/keep.pcap" --frames 4 --force >"$T/self.log" 2>&1
rc=$?
$AB dump "$T/keep.pcap" "$T/keep.dump" --raw >"$T/keep.dlog" 2>&1
kd=$(ls "$T/keep.dump" | grep -c '^d-')
check "record X --capture X --force replaces X with a complete recording ($kd depth frames)" \
    '[ $rc -eq 0 ] && [ "$(cksum <"$T/keep.pcap")" != "$sum" ] && [ "$kd" -ge 3 ] && [ -z "$(ls "$T" | grep "\.tmp\.")" ]'
exit 0
