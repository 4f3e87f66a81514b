#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# soak_report.sh REPORT [OUT] — puts the soak's figures (REPORT: what build/bench/soak printed) into
# OUT (docs/performance.md) as the section between the soak markers, replacing the last one or
# appended when there is none; `make bench` keeps the section when it rewrites the file.
set -eu
rep=$1
out=${2:-docs/performance.md}
[ -s "$rep" ] || { echo "soak_report: $rep: no report (run make soak)" >&2; exit 1; }
T=$(mktemp); trap 'rm -f "$T" "$T.sec"' EXIT
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
{
    echo "<!-- soak:begin -->"
    echo "## Soak (\`make soak\`)"
    echo
    echo "Run: $(date -u +%Y-%m-%dT%H:%MZ), commit $commit, $(nproc) cores, load average at the end $(cut -d' ' -f1-3 /proc/loadavg)."
    echo "The appliance loop (tests/soak/soak.c) on a 300-frame capture with injected packet faults,"
    echo "replayed over and over; every figure below is from that one run."
    echo
    echo '```'
    grep '^#\|^ok\|^not ok' "$rep" | sed 's/^# //'
    echo '```'
    echo "<!-- soak:end -->"
} >"$T.sec"
if [ -f "$out" ] && grep -q '^<!-- soak:begin -->$' "$out"; then
    awk -v sec="$T.sec" '
        /^<!-- soak:begin -->$/ { while ((getline l < sec) > 0) print l; skip = 1; next }
        /^<!-- soak:end -->$/ { skip = 0; next }
        !skip { print }' "$out" >"$T"
else
    { [ -f "$out" ] && cat "$out" && echo; cat "$T.sec"; } >"$T"
fi
cp "$T" "$out"
echo "soak_report: wrote the soak section of $out"
