#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# run.sh TEST... — runs unit-test binaries and shell tests, counts their "ok -", "not ok -" and
# "skip -" lines, and ends with one line "N passed, N failed, N skipped". A test that exits non-zero
# without printing a "not ok" line counts as one failure (a crash is never a pass).
# Env: TEST_FILTER=substring runs only matching tests; TEST_VERBOSE=1 prints every line.
passed=0; failed=0; skipped=0
log_dir=${TEST_LOG_DIR:-build/test-logs}
mkdir -p "$log_dir"
for t in "$@"; do
    case "$t" in *"${TEST_FILTER:-}"*) ;; *) continue ;; esac
    name=$(basename "$t")
    log="$log_dir/$name.log"
    start=$(date +%s)
    if [ -x "$t" ] && [ "${t%.sh}" = "$t" ]; then "$t" >"$log" 2>&1; else sh "$t" >"$log" 2>&1; fi
    rc=$?
    p=$(grep -c '^ok - ' "$log"); f=$(grep -c '^not ok - ' "$log"); s=$(grep -c '^skip - ' "$log")
    if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then
        f=1; echo "not ok - $name: exited with status $rc" >>"$log"
    fi
    passed=$((passed + p)); failed=$((failed + f)); skipped=$((skipped + s))
    secs=$(( $(date +%s) - start ))
    if [ "$f" -gt 0 ] || [ -n "${TEST_VERBOSE:-}" ]; then
        echo "---- $name ($p ok, $f failed, $s skipped, ${secs}s) log: $log"
        if [ "$f" -gt 0 ]; then grep -v '^ok - ' "$log" | tail -40; else cat "$log"; fi
    else
        echo "$name: $p ok, $s skipped (${secs}s)"
        grep '^skip - ' "$log" | sed 's/^/    /'
    fi
done
echo "$passed passed, $failed failed, $skipped skipped"
[ "$failed" -eq 0 ]
