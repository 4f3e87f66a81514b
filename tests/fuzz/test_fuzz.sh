#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_fuzz.sh [NAME...] — runs each libFuzzer target of tests/fuzz for FUZZ_SECONDS (2 by default:
# the short run of make test) from its committed seeds; FUZZ_LONG=1 (make fuzz) keeps a growing
# working corpus in $B/fuzz/corpus-NAME. One "ok" line per target with its executions, "not ok"
# with the crash file when a target finds one. Targets run FUZZ_JOBS at a time (default 1).
set -u
B=${B:-build}
secs=${FUZZ_SECONDS:-2}
names=${*:-kin_stream cap_pcap config lm_model det_model blend_basis proto_dec input}
out=$B/fuzz
mkdir -p "$out"
one() {
    n=$1
    bin=$out/fuzz_$n
    seeds=tests/fuzz/corpus/$n
    if [ ! -x "$bin" ]; then echo "skip - fuzz $n: $bin not built (needs clang, config/packages.debian)"; return; fi
    work=$out/corpus-$n
    # The short run is reproducible: a fixed seed, so CI and a developer see the same inputs.
    if [ -n "${FUZZ_LONG:-}" ]; then mkdir -p "$work"; seed=0; else rm -rf "$work"; mkdir -p "$work"; seed=${FUZZ_SEED:-1}; fi
    log=$out/fuzz-$n.log
    # The input target runs OpenCV's decoders and video plugins, which keep allocations for the
    # life of the process and unload (no module name to suppress by): leaks are not checked there;
    # ASan and UBSan still are, and check-sanitize checks our input code for leaks.
    leaks=1; [ "$n" = input ] && leaks=0
    ASAN_OPTIONS="detect_leaks=$leaks${ASAN_OPTIONS:+:$ASAN_OPTIONS}" \
    "$bin" -detect_leaks=$leaks -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=262144 -print_final_stats=1 -seed="$seed" \
        -artifact_prefix="$out/crash-$n-" "$work" "$seeds" >"$log" 2>&1
    rc=$?
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1)
    if [ $rc -eq 0 ]; then
        echo "ok - fuzz $n: ${execs:-?} executions in ${secs}s, $cov, no crash"
    else
        echo "not ok - fuzz $n: exit $rc after ${execs:-?} executions; $(ls "$out"/crash-"$n"-* 2>/dev/null | head -1)"
        grep -E "ERROR|SUMMARY|#0 |#1 |#2 |#3 " "$log" | head -12 | sed 's/^/#   /'
    fi
}
for n in $names; do one "$n"; done
exit 0
