# SPDX-License-Identifier: Apache-2.0
# ThreadSanitizer tests: the rings and triple buffers driven by real threads. Every source here is
# compiled with -fsanitize=thread (per-folder flags) and includes the header-only core/ring.h and
# core/tbuf.h itself, so no uninstrumented libcore object touches the shared memory. A TSAN report
# exits 66 (tsan_support.h), which the runner counts as a failure.
tests_tsan_CFLAGS += -fsanitize=thread

TESTS += test_tsan_ring
test_tsan_ring_SRCS := tests/tsan/test_tsan_ring.c
test_tsan_ring_DEPS :=
test_tsan_ring_LDLIBS := -fsanitize=thread

TESTS += test_tsan_tbuf
test_tsan_tbuf_SRCS := tests/tsan/test_tsan_tbuf.c
test_tsan_tbuf_DEPS :=
test_tsan_tbuf_LDLIBS := -fsanitize=thread
