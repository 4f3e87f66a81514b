/* SPDX-License-Identifier: Apache-2.0 */
/* alloc_count.h — counts heap calls, so a test can prove a code path allocates nothing.
 *
 * Link tests/support/alloc_count.c into the test (list it in the test's SRCS; it is compiled with
 * -fno-builtin-malloc and friends, see tests/unit/module.mk). It defines malloc, calloc, realloc,
 * reallocarray, free, posix_memalign, aligned_alloc, memalign, valloc and pvalloc, forwarding to
 * glibc's __libc_* functions, so calls made inside libc (strdup, fopen, qsort's buffer, printf's
 * stdout buffer) are counted too; tests/unit/test_alloc_count.c proves that.
 *
 *   alloc_count_arm();                 // zeroes the counters and starts counting
 *   run_300_frames();
 *   alloc_count_disarm();
 *   CHECK_EQ_INT(alloc_count_allocations(), 0);
 *
 * Counters are atomics (calls from every thread count). glibc only: other libcs lack __libc_*. */
#ifndef AVB_ALLOC_COUNT_H
#define AVB_ALLOC_COUNT_H
#include <stddef.h>

struct alloc_counts {
    long malloc, calloc, realloc, reallocarray, posix_memalign, aligned_alloc, memalign, valloc, pvalloc;
    long free;      /* free() of a non-NULL pointer */
    long free_null; /* free(NULL) */
    long bytes;     /* sum of requested sizes of the allocation calls */
};

void alloc_count_arm(void);
void alloc_count_disarm(void);
void alloc_count_get(struct alloc_counts *out);
/* All allocation calls (everything but free) since the last arm. */
long alloc_count_allocations(void);
#endif
