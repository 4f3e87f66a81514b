#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_cmd_options.sh — the option tables of `display` and `preview` (src/core/cli.h): a value that
# is not what the option takes is refused with exit status 2 and a line naming the option, the
# value and what was expected, before anything is opened or written.
set -u
. tests/support/fixture.sh
tfx_begin opts
n=0
one() {   # one EXPECTED-TEXT ARGS...
    want=$1; shift
    n=$((n + 1))
    "$AB" "$@" >"$T/out.$n" 2>&1
    rc=$?
    if [ $rc -eq 2 ] && grep -qF "$want" "$T/out.$n"; then echo "ok - $* refused: $want"
    else echo "not ok - $* (exit $rc)"; head -3 "$T/out.$n" | sed 's/^/#   /'; fi
}
one "avatarbox display: --frames 'abc': expected a whole number from 1 to" display --port /dev/null --frames abc
one "avatarbox display: --panels '9': expected a whole number from 1 to 4" display --port /dev/null --panels 9
one "avatarbox display: --idle-ms needs a value" display --port /dev/null --idle-ms
one "avatarbox display: unknown option '--sise'" display --port /dev/null --sise 64x64
one "avatarbox preview: --size '64': expected WxH" preview --demo --size 64
one "avatarbox preview: --yaw 'left': expected a number from -90 to 90" preview --demo --yaw left
one "avatarbox preview: --png-every '-3': expected a whole number" preview --demo --png-every -3 --out "$T/x.avi"
[ ! -e "$T/x.avi" ] && echo "ok - a refused preview wrote nothing" || echo "not ok - a refused preview wrote $T/x.avi"
