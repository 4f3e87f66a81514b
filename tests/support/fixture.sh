# SPDX-License-Identifier: Apache-2.0
# fixture.sh — the setup the shell tests share: the build and its capture and replay tools, a
# scratch folder, and the "ok -" / "not ok -" / "skip -" lines tests/run.sh counts. Sourced from
# the repository root (where make test runs them):
#
#   . tests/support/fixture.sh
#   tfx_begin NAME               T = a fresh folder ${TMPDIR:-/tmp}/avb-NAME.XXXXXX, removed at
#                                exit after every pid in $PIDS was sent SIGTERM
#   tfx_need NAME FILE...        "skip - NAME: FILE is not built" and exit 0 when one is missing
#   check NAME COND [LOG]        "ok - NAME" when COND (eval'd) holds, else "not ok - NAME" and the
#                                last $TFX_TAIL (5) lines of LOG as "#   " comments
#   pass NAME; fail NAME [LINE...]  the same lines for a test that decides by itself
#
# Variables: B (the build folder: $B or build), AB ($B/avatarbox), SHIM (the replay shim, absolute),
# CAP ($B/default-capture.pcap), SCENE ($B/default-scene: frames, truth.csv), DATA (the shared
# data: $AVATARBOX_SHARED_DATA or ../shared/data; a test that needs it skips without it).
B=${B:-build}
AB=$B/avatarbox
SHIM=$PWD/$B/libusb-replay.so
CAP=$B/default-capture.pcap
SCENE=$B/default-scene
DATA=${AVATARBOX_SHARED_DATA:-../shared/data}
PIDS=""
T=""

tfx_cleanup() {
    for _tfx_p in $PIDS; do kill "$_tfx_p" 2>/dev/null; done
    [ -z "$T" ] || rm -rf "$T"
}

tfx_begin() {
    T=$(mktemp -d "${TMPDIR:-/tmp}/avb-$1.XXXXXX") || { echo "not ok - $1: no scratch folder"; exit 1; }
    trap tfx_cleanup EXIT
}

tfx_need() {
    _tfx_name=$1; shift
    for _tfx_f in "$@"; do
        [ -e "$_tfx_f" ] || { echo "skip - $_tfx_name: $_tfx_f is not built"; exit 0; }
    done
}

check() {
    if eval "$2"; then echo "ok - $1"
    else
        echo "not ok - $1"
        [ $# -lt 3 ] || sed 's/^/#   /' "$3" 2>/dev/null | tail -"${TFX_TAIL:-5}"
    fi
}

pass() { echo "ok - $1"; }
fail() { echo "not ok - $1"; shift; for _tfx_l in "$@"; do echo "#   $_tfx_l"; done; }
