#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_systemd_unit.sh — board/common/avatarbox.service passes `systemd-analyze verify` with no
# message at all (an unknown directive or system-call group is only a warning there, so any output
# fails), after pointing ExecStart at the built binary (verify wants it to exist; nothing else of the
# unit is changed); the unit has the directives the kiosk relies on; a broken copy is rejected (the
# check can fail). Skips when systemd-analyze is absent or cannot run here (package systemd).
B=${B:-build}
unit=board/common/avatarbox.service
tmp=$(mktemp -d /tmp/avb_unit.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
pass() { echo "ok - $1"; }
fail() { echo "not ok - $1"; shift; for l in "$@"; do echo "#   $l"; done; }
if ! command -v systemd-analyze >/dev/null 2>&1; then
    echo "skip - systemd_unit_verify: systemd-analyze not installed (Debian package systemd)"; exit 0
fi
bin=$(cd "$(dirname "$B/avatarbox")" 2>/dev/null && pwd)/avatarbox
[ -x "$bin" ] || { echo "skip - systemd_unit_verify: $B/avatarbox is not built"; exit 0; }
# a trivially valid unit first: if even that fails, verify cannot work in this environment
printf '[Service]\nType=oneshot\nExecStart=/bin/true\n' >"$tmp/probe.service"
if ! systemd-analyze verify "$tmp/probe.service" >"$tmp/probe.out" 2>&1; then
    echo "skip - systemd_unit_verify: systemd-analyze verify does not run here: $(head -1 "$tmp/probe.out")"; exit 0
fi
sed "s#^ExecStart=/usr/bin/avatarbox #ExecStart=$bin #" "$unit" >"$tmp/avatarbox.service"
systemd-analyze verify "$tmp/avatarbox.service" >"$tmp/out" 2>&1
rc=$?
if [ $rc -eq 0 ] && [ ! -s "$tmp/out" ] && ! cmp -s "$unit" "$tmp/avatarbox.service"; then pass "systemd_unit_verify (systemd $(systemd-analyze --version | sed -n '1s/^systemd \([0-9]*\).*/\1/p'))"
else fail "systemd_unit_verify" "exit $rc" "$(cat "$tmp/out")"; fi

missing=""
for d in Type=notify NotifyAccess=main WatchdogSec= Restart=on-failure RestartPreventExitStatus= NoNewPrivileges=yes \
         ProtectSystem=strict ReadOnlyPaths= DevicePolicy=closed "DeviceAllow=char-usb_device rw" LimitRTPRIO= \
         LimitMEMLOCK=infinity User=avatarbox StartLimitAction=; do
    grep -q "^$d" "$unit" || missing="$missing '$d'"
done
allowed=$(sed -n 's/^DeviceAllow=\([^ ]*\).*/\1/p' "$unit" | sort | tr '\n' ' ')
if [ -z "$missing" ]; then pass "systemd_unit_directives (devices: $allowed)"
else fail "systemd_unit_directives" "missing:$missing"; fi

# the same check sees a mistake
sed 's/^NoNewPrivileges=yes/NoNewPrivilege=yes/' "$tmp/avatarbox.service" >"$tmp/bad.service"
systemd-analyze verify "$tmp/bad.service" >"$tmp/bad.out" 2>&1
if [ -s "$tmp/bad.out" ]; then pass "systemd_unit_verify_sees_a_typo ($(head -1 "$tmp/bad.out" | sed 's/^[^:]*:[0-9]*: //'))"
else fail "systemd_unit_verify_sees_a_typo" "no message for NoNewPrivilege="; fi
exit 0
