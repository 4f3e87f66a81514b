#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_version.sh — `avatarbox version` prints the build configuration, each field checked against
# an independent source: the board and build kind, the commands of commands.def this build has,
# the run-time versions of libusb, libgpiod and OpenCV against pkg-config, each model's format
# version and CRC-32 against the bytes of its header (od), "absent" for a model that is not there,
# the compiler against gcc -dumpfullversion and the OPT of the build; the kiosk build (make
# BOARD=host-kiosk, built here like tests/build/test_kiosk_ldd.sh does) has the kiosk commands
# only and no OpenCV.
set -u
. tests/support/fixture.sh
tfx_begin version
TFX_TAIL=6
field() { sed -n "s/^$1: //p" "$2"; }

$AB version >"$T/v.txt" 2>"$T/v.err"
rc=$?
sed 's/^/# /' "$T/v.txt"
check "version exits 0 with five lines (exit $rc)" '[ $rc -eq 0 ] && [ "$(wc -l <"$T/v.txt")" -eq 5 ]' "$T/v.txt"
check "the first line names the board and the build kind" 'head -1 "$T/v.txt" | grep -q "(board linux-pc, host build, "' "$T/v.txt"
all=$(sed -n 's/^CMD(\([a-z]*\),.*/\1/p' src/app/commands.def | tr '\n' ' ' | sed 's/ $//')
kiosk=$(sed -n 's/^CMD(\([a-z]*\), [a-z_]*, KIOSK,.*/\1/p' src/app/commands.def | tr '\n' ' ' | sed 's/ $//')
check "commands: every command of commands.def ($all)" '[ "$(field commands "$T/v.txt")" = "$all" ]' "$T/v.txt"
be=$(field backends "$T/v.txt")
usb=$(pkg-config --modversion libusb-1.0 2>/dev/null); gpiod=$(pkg-config --modversion libgpiod 2>/dev/null)
cv=$(pkg-config --modversion opencv4 2>/dev/null)
check "backends: libusb $usb, libgpiod $gpiod, OpenCV $cv (pkg-config)" \
    'echo "$be" | grep -q "usb libusb $usb\." && echo "$be" | grep -q "gpio libgpiod [0-9.]* (library $gpiod)" &&
     echo "$be" | grep -q "opencv $cv\( (plugin [^)]*)\)\?\$"' "$T/v.txt"
# the files as the search found them (absolute paths: src/core/paths.h)
models=$(sed -n 's/^models ([^)]*avatarbox.conf): //p' "$T/v.txt")
bad=""
for m in lm68.bin:8:20 face_hog.bin:4:76 face_cascade.bin:4:60; do
    f=$B/models/${m%%:*}; o=${m#*:}; vo=${o%%:*}; co=${o#*:}
    [ -r "$f" ] || { bad="$bad ${m%%:*}(no file)"; continue; }
    v=$(od -An -tu4 -j"$vo" -N4 "$f" | tr -d ' '); c=$(od -An -tx4 -j"$co" -N4 "$f" | tr -d ' ')
    echo "$models" | grep -q "/models/${m%%:*} v$v crc32 $c (" || bad="$bad ${m%%:*}(want v$v crc32 $c)"
done
bv=$(od -An -tu2 -j4 -N2 $B/basis/face.avbs | tr -d ' '); bc=$(od -An -tx4 -j20 -N4 $B/basis/face.avbs | tr -d ' ')
echo "$models" | grep -q "basis [^ ]*/basis/face.avbs v$bv crc32 $bc (" || bad="$bad basis(want v$bv crc32 $bc)"
check "models: format version and stored CRC-32 of each, as in the file headers (wrong:${bad:- none})" '[ -z "$bad" ]' "$T/v.txt"
printf '[faces]\nmodels = %s/none\n[blend]\nbasis = %s/none.avbs\n' "$T" "$T" >"$T/c.conf"
$AB version --config "$T/c.conf" >"$T/n.txt" 2>&1
check "a model that is not there is named absent" \
    'grep -q "^models ($T/c.conf): $T/none/lm68.bin absent;" "$T/n.txt" && grep -q "basis $T/none.avbs absent" "$T/n.txt"' "$T/n.txt"
$AB version --config "$T/no-such.conf" >"$T/d.txt" 2>"$T/d.err"
rc=$?
check "a config file that does not load: the defaults, and the line says so (exit $rc)" \
    '[ $rc -eq 0 ] && grep -q "^models (the defaults: not read: $T/no-such.conf): [^ ]*/models/lm68.bin" "$T/d.txt"' "$T/d.txt"
gv=$(gcc -dumpfullversion 2>/dev/null)
check "build: the compiler (gcc $gv) and OPT" \
    'field build "$T/v.txt" | grep -q "^gcc $gv, OPT -O2, C11, no sanitizers"' "$T/v.txt"
$AB version --help >"$T/h.txt"
check "version --help names every line" \
    '(for w in board commands backends libusb libgpiod opencv models CRC-32 compiler; do grep -q "$w" "$T/h.txt" || exit 1; done)' "$T/h.txt"

kb=$B/host-kiosk
if env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL -u B nice make --no-print-directory -j2 BOARD=host-kiosk HOST_B="$B" \
        B="$kb" >"$T/kiosk.log" 2>&1 && [ -x "$kb/avatarbox" ]; then
    "$kb/avatarbox" version >"$T/k.txt" 2>&1
    rc=$?
    sed 's/^/# kiosk: /' "$T/k.txt"
    check "kiosk: board host-kiosk, the kiosk commands only ($kiosk), no OpenCV (exit $rc)" \
        '[ $rc -eq 0 ] && head -1 "$T/k.txt" | grep -q "(board host-kiosk, kiosk build, " &&
         [ "$(field commands "$T/k.txt")" = "$kiosk" ] && field backends "$T/k.txt" | grep -q "opencv none"' "$T/k.txt"
else
    echo "not ok - the kiosk build (make BOARD=host-kiosk) failed"; tail -5 "$T/kiosk.log" | sed 's/^/#   /'
fi
exit 0
