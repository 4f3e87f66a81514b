/* SPDX-License-Identifier: Apache-2.0 */
/* alloc_count.c — the allocator interposer of alloc_count.h (glibc's "replacing malloc" contract:
 * a program may define these functions; libc's own internal calls then go through them too). */
#include "alloc_count.h"
#include <errno.h>
#include <malloc.h>
#include <stdatomic.h>
#include <stdint.h>
#include <execinfo.h>
#include <stdlib.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__)
/* Under AddressSanitizer (make check-sanitize) the real allocator is ASan's: its interceptors are
 * exported as __interceptor_NAME, so the counts stay exact and ASan still sees every block. */
#define REAL(f) __interceptor_##f
extern void *__interceptor_malloc(size_t size);
extern void *__interceptor_calloc(size_t n, size_t size);
extern void *__interceptor_realloc(void *p, size_t size);
extern void __interceptor_free(void *p);
extern void *__interceptor_memalign(size_t align, size_t size);
extern void *__interceptor_valloc(size_t size);
extern void *__interceptor_pvalloc(size_t size);
#else
/* glibc's exported implementations (GLIBC_2.0 symbols). */
#define REAL(f) __libc_##f
extern void *__libc_malloc(size_t size);
extern void *__libc_calloc(size_t n, size_t size);
extern void *__libc_realloc(void *p, size_t size);
extern void __libc_free(void *p);
extern void *__libc_memalign(size_t align, size_t size);
extern void *__libc_valloc(size_t size);
extern void *__libc_pvalloc(size_t size);
#endif

enum { C_MALLOC, C_CALLOC, C_REALLOC, C_REALLOCARRAY, C_POSIX_MEMALIGN, C_ALIGNED_ALLOC, C_MEMALIGN, C_VALLOC,
       C_PVALLOC, C_FREE, C_FREE_NULL, C_BYTES, C_N };
static _Atomic long counts[C_N];
static atomic_int armed;

/* ALLOC_COUNT_TRACE=N: the first N allocations while armed print their call stack to stderr (to find
 * who allocates); backtrace() is warmed up at arm time, since its first call loads libgcc. */
static int trace_left;
static _Thread_local int in_trace;

static void trace(void)
{
    if (in_trace || trace_left <= 0) return;
    in_trace = 1;
    trace_left--;
    void *pc[24];
    int n = backtrace(pc, 24);
    static const char hdr[] = "alloc_count: allocation while armed:\n";
    if (write(2, hdr, sizeof hdr - 1) < 0) { /* nothing to do */ }
    backtrace_symbols_fd(pc, n, 2);
    in_trace = 0;
}

static inline void count(int which, size_t bytes)
{
    if (!atomic_load_explicit(&armed, memory_order_relaxed)) return;
    if (trace_left > 0 && which != C_FREE && which != C_FREE_NULL) trace();
    atomic_fetch_add_explicit(&counts[which], 1, memory_order_relaxed);
    if (bytes) atomic_fetch_add_explicit(&counts[C_BYTES], (long)bytes, memory_order_relaxed);
}

void alloc_count_arm(void)
{
    const char *t = getenv("ALLOC_COUNT_TRACE");
    if (t && *t) {
        void *pc[2];
        backtrace(pc, 2); /* warm up: loads libgcc now, not while armed */
        trace_left = atoi(t);
    }
    for (int i = 0; i < C_N; i++) atomic_store(&counts[i], 0);
    atomic_store(&armed, 1);
}

void alloc_count_disarm(void) { atomic_store(&armed, 0); }

void alloc_count_get(struct alloc_counts *o)
{
    o->malloc = atomic_load(&counts[C_MALLOC]);
    o->calloc = atomic_load(&counts[C_CALLOC]);
    o->realloc = atomic_load(&counts[C_REALLOC]);
    o->reallocarray = atomic_load(&counts[C_REALLOCARRAY]);
    o->posix_memalign = atomic_load(&counts[C_POSIX_MEMALIGN]);
    o->aligned_alloc = atomic_load(&counts[C_ALIGNED_ALLOC]);
    o->memalign = atomic_load(&counts[C_MEMALIGN]);
    o->valloc = atomic_load(&counts[C_VALLOC]);
    o->pvalloc = atomic_load(&counts[C_PVALLOC]);
    o->free = atomic_load(&counts[C_FREE]);
    o->free_null = atomic_load(&counts[C_FREE_NULL]);
    o->bytes = atomic_load(&counts[C_BYTES]);
}

long alloc_count_allocations(void)
{
    long n = 0;
    for (int i = C_MALLOC; i <= C_PVALLOC; i++) n += atomic_load(&counts[i]);
    return n;
}

void *malloc(size_t size)
{
    count(C_MALLOC, size);
    return REAL(malloc)(size);
}

void *calloc(size_t n, size_t size)
{
    count(C_CALLOC, n * size);
    return REAL(calloc)(n, size);
}

void *realloc(void *p, size_t size)
{
    count(C_REALLOC, size);
    return REAL(realloc)(p, size);
}

void *reallocarray(void *p, size_t n, size_t size)
{
    count(C_REALLOCARRAY, n * size);
    if (size && n > SIZE_MAX / size) {
        errno = ENOMEM;
        return NULL;
    }
    return REAL(realloc)(p, n * size);
}

void free(void *p)
{
    count(p ? C_FREE : C_FREE_NULL, 0);
    REAL(free)(p);
}

int posix_memalign(void **out, size_t align, size_t size)
{
    count(C_POSIX_MEMALIGN, size);
    if (align < sizeof(void *) || (align & (align - 1))) return EINVAL;
    void *p = REAL(memalign)(align, size);
    if (!p) return ENOMEM;
    *out = p;
    return 0;
}

void *aligned_alloc(size_t align, size_t size)
{
    count(C_ALIGNED_ALLOC, size);
    return REAL(memalign)(align, size);
}

void *memalign(size_t align, size_t size)
{
    count(C_MEMALIGN, size);
    return REAL(memalign)(align, size);
}

void *valloc(size_t size)
{
    count(C_VALLOC, size);
    return REAL(valloc)(size);
}

void *pvalloc(size_t size)
{
    count(C_PVALLOC, size);
    return REAL(pvalloc)(size);
}
