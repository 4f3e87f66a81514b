#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# check-sanitize.sh SAN_B B "TESTS" "VALGRIND_TESTS" — runs SAN_B/tests/NAME for every NAME with
# ASan+UBSan options that turn every report into a failure (leaks included); tests and the
# appliance that re-execute themselves under the replay shim preload the sanitizer runtime first
# and the sanitized shim after it (AVATARBOX_PRELOAD_FIRST; tools they run, such as tshark, get no
# preload), then B/tests/NAME of VALGRIND_TESTS under valgrind
# (memcheck, leaks of definite kind, errors fail). Counting and logs: tests/run.sh.
set -u
san_b=$1; b=$2; tests=$3; vg_tests=$4
top=$(pwd)
asan_rt=$(gcc -print-file-name=libasan.so)
supp=$top/tests/sanitize/lsan.supp
status=0

# data and tools the tests read from their build folder (models, decoders, the scene generator):
# the normal build's
for d in models tools test-data mesh npm default-scene avb-mkscene basis; do
    [ -e "$san_b/$d" ] || [ ! -e "$b/$d" ] || ln -s "$top/$b/$d" "$san_b/$d"
done
bins=""; loop_bins=""
for t in $tests; do
    case "$t" in test_loop_*) loop_bins="$loop_bins $san_b/tests/$t" ;; *) bins="$bins $san_b/tests/$t" ;; esac
done
san_env() {
    ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:exitcode=23:detect_stack_use_after_return=0:strict_string_checks=0" \
    UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=24" \
    LSAN_OPTIONS="suppressions=$supp:print_suppressions=0" \
    AVATARBOX_PRELOAD_FIRST="$asan_rt" \
    RP_SHIM="$top/$san_b/libusb-replay.so" \
    AVATARBOX_REPLAY_LIB="$top/$san_b/libusb-replay.so" \
    TEST_LOG_DIR="$san_b/test-logs" "$@"
}
echo "== ASan+UBSan: $(echo $tests | wc -w) test binaries from $san_b"
san_env tests/run.sh $bins || status=1
# the loop tests: at a fifth of the recorded pace, allocations counted, frame counts not checked
echo "== ASan+UBSan: the loop tests at 0.2x the recorded pace (AVB_LOOP_SLOW)"
AVATARBOX_REPLAY_SPEED=0.2 AVB_LOOP_SLOW=1 san_env tests/run.sh $loop_bins || status=1

# the sanitized avatarbox on the default capture (the loop, the driver's tables) and on a
# photograph (the faces command: every arena released at exit)
echo "== ASan+UBSan: $san_b/avatarbox run and faces"
photo=$top/tests/fuzz/corpus/none
for p in ../shared/data/faces/lfpw-train/image_0001.png; do [ -r "$p" ] && photo=$p; done
[ -r "$photo" ] || { photo=$san_b/photo.ppm; printf 'P6 64 48 255\n' >"$photo"; head -c 9216 /dev/zero >>"$photo"; }
for cmd in "run --frames 60" "faces $photo"; do
    # shellcheck disable=SC2086
    ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:exitcode=23" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=24" \
    LSAN_OPTIONS="suppressions=$supp:print_suppressions=0" AVATARBOX_PRELOAD_FIRST="$asan_rt" \
    AVATARBOX_REPLAY_LIB="$top/$san_b/libusb-replay.so" \
        "$san_b/avatarbox" $cmd >"$san_b/test-logs/avatarbox-${cmd%% *}.log" 2>&1
    rc=$?
    if [ $rc -eq 0 ] && ! grep -q "runtime error\|Sanitizer" "$san_b/test-logs/avatarbox-${cmd%% *}.log"; then
        echo "avatarbox $cmd: clean"
    else
        echo "---- avatarbox $cmd: exit $rc; log $san_b/test-logs/avatarbox-${cmd%% *}.log"
        grep -A8 "runtime error\|ERROR: " "$san_b/test-logs/avatarbox-${cmd%% *}.log" | head -20
        status=1
    fi
done

echo "== valgrind (memcheck): $vg_tests"
vlog=$san_b/valgrind-logs
mkdir -p "$vlog"
for t in $vg_tests; do
    case "$t" in *loop_alloc4*) cap=$b/test-data/loop4-150.pcap ;; *) cap=$b/test-data/loop-310.pcap ;; esac
    # already "re-executed": the shim is preloaded here, so valgrind follows no exec
    AVATARBOX_REPLAY_ACTIVE=1 AVATARBOX_REPLAY="$top/$cap" AVATARBOX_REPLAY_SPEED=0.25 AVB_LOOP_SLOW=1 \
    LD_PRELOAD="$top/$b/libusb-replay.so" \
        valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
        --suppressions="$top/tests/sanitize/valgrind.supp" --log-file="$vlog/$t.valgrind" \
        "$b/tests/$t" >"$vlog/$t.log" 2>&1
    rc=$?
    p=$(grep -c '^ok - ' "$vlog/$t.log"); f=$(grep -c '^not ok - ' "$vlog/$t.log")
    errs=$(grep -c 'ERROR SUMMARY: [1-9]\|definitely lost: [1-9]\|Invalid \|uninitialised' "$vlog/$t.valgrind")
    if [ $rc -eq 0 ] && [ "$f" -eq 0 ] && [ "$p" -gt 0 ] && [ "$errs" -eq 0 ]; then
        echo "$t under valgrind: $p ok, clean"
    else
        echo "---- $t under valgrind: exit $rc, $p ok, $f failed; logs $vlog/$t.log $vlog/$t.valgrind"
        grep -v '^ok - ' "$vlog/$t.log" | tail -15
        head -40 "$vlog/$t.valgrind"
        status=1
    fi
done
[ $status -eq 0 ] && echo "check-sanitize: clean" || echo "check-sanitize: FAILED"
exit $status
