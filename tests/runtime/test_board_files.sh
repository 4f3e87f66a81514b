#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_board_files.sh — the board data (board/README.md): every data board's gpio.conf and
# serial.conf have their section and keys, the chip labels are the ones of the SoC (rpi4
# pinctrl-bcm2711, rpi5 pinctrl-rp1, host none), the four lines are distinct GPIO<n> names off the
# UART pins; board.h of each build board agrees with its data folder; the udev rules cover every
# Kinect id of docs/reference/kinect-v1-protocol.md with autosuspend off and keep ModemManager off
# the display controller. Prints ok/not ok lines.
pass() { echo "ok - $1"; }
fail() { echo "not ok - $1"; shift; for l in "$@"; do echo "#   $l"; done; }
# value FILE SECTION KEY: the value (quotes and inline comments removed), empty when absent
value() {
    awk -v s="[$2]" -v k="$3" '
        /^[ \t]*[#;]/ { next }
        /^[ \t]*\[/ { sec = $0; gsub(/[ \t]/, "", sec); next }
        sec == s && $0 ~ "^[ \t]*" k "[ \t]*=" {
            v = $0; sub(/^[^=]*=[ \t]*/, "", v); sub(/[ \t]+[#;].*$/, "", v); sub(/[ \t]+$/, "", v)
            gsub(/^"|"$/, "", v); print v; found = 1; exit }
        END { if (!found) exit 1 }' "$1"
}
hdef() { sed -n "s/^#define $2 *\"\([^\"]*\)\".*/\1/p" "$1"; }

for b in host rpi4 rpi5; do
    g=board/$b/gpio.conf; s=board/$b/serial.conf
    bad=""
    [ -f "$g" ] && [ -f "$s" ] && [ -f "board/$b/NOTES.md" ] || bad="missing files"
    chip=$(value "$g" gpio chip) || bad="$bad no chip key"
    case $b in host) want="" ;; rpi4) want=pinctrl-bcm2711 ;; rpi5) want=pinctrl-rp1 ;; esac
    [ "$chip" = "$want" ] || bad="$bad chip '$chip' (want '$want')"
    lines=""
    for k in face_present frame_strobe heartbeat fault; do
        v=$(value "$g" gpio $k) || { bad="$bad no $k"; continue; }
        # a Pi header line is GPIO<n>; the host (a USB adapter or gpio-sim) names its lines avb-*
        case "$b:$v" in host:avb-*|*:GPIO[0-9]|*:GPIO[1-9][0-9]) ;; *) bad="$bad $k='$v' is not GPIO<n> (avb-<name> on host)" ;; esac
        case "$v" in GPIO14|GPIO15) bad="$bad $k on a UART pin ($v)" ;; esac
        lines="$lines $v"
    done
    [ "$(echo $lines | tr ' ' '\n' | sort -u | wc -l)" -eq 4 ] || bad="$bad lines not distinct:$lines"
    # no key outside the documented ones
    extra=$(awk '/^[ \t]*[#;\[]/ || !NF { next } { sub(/[ \t]*=.*/, ""); print }' "$g" | grep -vx 'chip\|face_present\|frame_strobe\|heartbeat\|fault')
    [ -z "$extra" ] || bad="$bad unknown keys: $extra"
    for k in display uart; do
        v=$(value "$s" serial $k) || { bad="$bad no serial $k"; continue; }
        case "$v" in /dev/*) ;; *) bad="$bad serial $k='$v' is not a /dev path" ;; esac
    done
    if [ -z "$bad" ]; then pass "board_${b}_data_files (chip '${chip}', lines$lines)"
    else fail "board_${b}_data_files" "$bad"; fi
done

for b in linux-pc host-kiosk rpi4 rpi5; do
    h=board/$b/board.h
    d=$(hdef "$h" BOARD_DATA_DIR)
    bad=""
    [ -f "$d/gpio.conf" ] || bad="BOARD_DATA_DIR '$d' has no gpio.conf"
    [ "$(hdef "$h" BOARD_NAME)" = "$b" ] || bad="$bad BOARD_NAME"
    [ -f "board/$b/board.mk" ] && grep -q "^BOARD_NAME := $b\$" "board/$b/board.mk" || bad="$bad board.mk"
    if [ -z "$bad" ]; then
        [ "$(hdef "$h" BOARD_GPIO_CHIP_LABEL)" = "$(value "$d/gpio.conf" gpio chip)" ] || bad="$bad chip label"
        [ "$(hdef "$h" BOARD_UART_PATH)" = "$(value "$d/serial.conf" serial uart)" ] || bad="$bad UART path"
        [ "$(hdef "$h" BOARD_DISPLAY_PATH)" = "$(value "$d/serial.conf" serial display)" ] || bad="$bad display path"
        for p in FACE:face_present STROBE:frame_strobe HEARTBEAT:heartbeat FAULT:fault; do
            [ "$(hdef "$h" BOARD_GPIO_LINE_${p%%:*})" = "$(value "$d/gpio.conf" gpio ${p#*:})" ] || bad="$bad line ${p#*:}"
        done
    fi
    if [ -z "$bad" ]; then pass "board_${b}_header_agrees_with_$(basename "$d")"
    else fail "board_${b}_header_agrees" "$bad"; fi
done

# every 045e:XXXX of the reference's device table has a rule with the avatarbox group and autosuspend off
ids=$(sed -n '/^| .*045e:/p' docs/reference/kinect-v1-protocol.md | grep -o '045e:[0-9a-f]\{4\}\( / [0-9a-f]\{4\}\)*' |
      sed 's/045e://; s# / # #g' | tr ' ' '\n' | sort -u)
r=board/common/51-avatarbox-kinect.rules
missing=""
for id in $ids 02c2; do
    grep -q "ATTR{idVendor}==\"045e\", ATTR{idProduct}==\"$id\", MODE=\"0660\", GROUP=\"avatarbox\", ATTR{power/control}=\"on\"" "$r" || missing="$missing $id"
done
cams=$(grep -c 'TAG+="systemd", SYMLINK+="kinect-camera"' "$r")
if [ -n "$ids" ] && [ -z "$missing" ] && [ "$cams" -eq 2 ]; then pass "udev_kinect_ids ($(echo $ids 02c2))"
else fail "udev_kinect_ids" "ids from the reference: $(echo $ids); without a rule:$missing; camera rules tagged for systemd: $cams"; fi
d=board/common/52-avatarbox-display.rules
if grep -q 'SUBSYSTEM=="tty".*SYMLINK+="avatar-display".*ENV{ID_MM_DEVICE_IGNORE}="1"' "$d" &&
   grep -q 'SUBSYSTEM=="usb".*ENV{ID_MM_DEVICE_IGNORE}="1".*ATTR{power/control}="on"' "$d"; then
    pass "udev_display_controller_modemmanager_ignored"
else fail "udev_display_controller_modemmanager_ignored" "$(grep -v '^#' "$d")"; fi
# udev syntax: every rule line is comma-separated KEY op "value" pairs
bad=$(grep -hv '^#\|^$' board/common/*.rules | awk '{ n = split($0, f, /", */); for (i = 1; i <= n; i++) { x = f[i]; if (x == "") continue;
      if (x !~ /^[A-Z_]+(\{[A-Za-z_\/]+\})?(==|!=|\+=|=|:=)"/) { print; break } } }')
if [ -z "$bad" ]; then pass "udev_rules_syntax"; else fail "udev_rules_syntax" "$bad"; fi
exit 0
