#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_cli_messages.sh — messages of the commands on bad input: the run statistics count short and
# truncated packets, an over-long --capture path is an error naming the limit (never cut), an image
# over the detector's size names the file, and ensure-deps as a non-root user says what is missing
# and how to install it before it claims to install anything.
set -u
. tests/support/fixture.sh
tfx_begin cli

$AB synth "$T/tr.pcap" --depth $B/default-scene --rgb $B/default-scene --frames 12 --truncate 6 --seed 5 >/dev/null 2>&1
$AB run --capture "$T/tr.pcap" --set faces.enabled=false >"$T/run.log" 2>&1
line=$(grep "total:" "$T/run.log")
echo "# $line"
short=$(echo "$line" | sed -n 's/.*short\/long \([0-9]*\).*/\1/p')
check "run statistics count the 6 truncated packets as short ($short)" '[ "${short:-0}" -eq 6 ]' "$T/run.log"

long=/tmp/$(printf 'a%.0s' $(seq 1 300))
$AB run --capture "$long" --frames 1 >"$T/long.log" 2>&1
rc=$?
check "a 305-character --capture path is an error naming the limit (exit $rc)" \
    '[ $rc -eq 2 ] && grep -q "the path has 305 characters, the limit is 255" "$T/long.log"' "$T/long.log"

printf 'P5 5000 100 255\n' >"$T/wide.pgm"; head -c 500000 /dev/zero >>"$T/wide.pgm"
$AB faces "$T/wide.pgm" >"$T/wide.log" 2>&1
rc=$?
check "an image over the detector's size names the file and the limit (exit $rc)" \
    '[ $rc -eq 1 ] && grep -q "wide.pgm: 5000x100 pixels, larger than the detector.s limit of 4096" "$T/wide.log"' "$T/wide.log"

# ensure-deps in a copy of the tree whose package list names a package that does not exist
mkdir -p "$T/tree/src/tools" "$T/tree/config"
cp src/tools/ensure-deps.sh "$T/tree/src/tools/"
printf 'build avatarbox-no-such-package   # test\n' >"$T/tree/config/packages.debian"
chmod -R a+rX "$T"
if [ "$(id -u)" = 0 ] && command -v setpriv >/dev/null 2>&1; then
    setpriv --reuid=65534 --regid=65534 --clear-groups sh "$T/tree/src/tools/ensure-deps.sh" build >"$T/deps.log" 2>&1
    rc=$?
elif [ "$(id -u)" != 0 ]; then
    sh "$T/tree/src/tools/ensure-deps.sh" build >"$T/deps.log" 2>&1
    rc=$?
else
    rc=skip
fi
if [ "$rc" = skip ]; then
    echo "skip - ensure-deps as non-root: no setpriv to drop root"
else
    check "ensure-deps as non-root names what is missing and the install command, claims no install (exit $rc)" \
        '[ "$rc" -eq 1 ] && grep -q "missing Debian packages.*avatarbox-no-such-package" "$T/deps.log" &&
         grep -q "apt-get install --no-install-recommends.*avatarbox-no-such-package" "$T/deps.log" &&
         ! grep -q "installing" "$T/deps.log"' "$T/deps.log"
fi
exit 0
