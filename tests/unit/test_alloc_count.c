/* SPDX-License-Identifier: Apache-2.0 */
/* The allocator interposer counts every entry point, calls made inside libc, and calls from threads,
 * so "zero allocations" in the loop tests means something. */
#include "../support/test.h"
#include "../support/alloc_count.h"
#include <errno.h>
#include <gnu/libc-version.h>
#include <stdint.h>
#include <malloc.h>
#include <pthread.h>
#include <stdatomic.h>

static void *volatile sink; /* keeps the compiler from eliding malloc/free pairs */
/* Called through volatile pointers: GCC would rewrite realloc(NULL, n) as malloc and drop free(NULL). */
static void *(*volatile realloc_fn)(void *, size_t) = realloc;
static void (*volatile free_fn)(void *) = free;

TEST(counts_each_entry_point_while_armed)
{
    struct alloc_counts c;
    void *p = NULL;
    alloc_count_arm();
    sink = malloc(10); free(sink);
    sink = calloc(3, 8); free(sink);
    sink = realloc_fn(NULL, 16); sink = realloc_fn(sink, 64); free(sink);
    sink = reallocarray(NULL, 4, 8); free(sink);
    CHECK_EQ_INT(posix_memalign(&p, 64, 100), 0); sink = p; free(sink);
    sink = aligned_alloc(64, 128); free(sink);
    sink = memalign(32, 50); free(sink);
    sink = valloc(10); free(sink);
    sink = pvalloc(10); free(sink);
    free_fn(NULL);
    alloc_count_disarm();
    alloc_count_get(&c);
    CHECK_EQ_INT(c.malloc, 1);
    CHECK_EQ_INT(c.calloc, 1);
    CHECK_EQ_INT(c.realloc, 2);
    CHECK_EQ_INT(c.reallocarray, 1);
    CHECK_EQ_INT(c.posix_memalign, 1);
    CHECK_EQ_INT(c.aligned_alloc, 1);
    CHECK_EQ_INT(c.memalign, 1);
    CHECK_EQ_INT(c.valloc, 1);
    CHECK_EQ_INT(c.pvalloc, 1);
    CHECK_EQ_INT(c.free, 9);
    CHECK_EQ_INT(c.free_null, 1);
    CHECK_EQ_INT(c.bytes, 10 + 24 + 16 + 64 + 32 + 100 + 128 + 50 + 10 + 10);
    CHECK_EQ_INT(alloc_count_allocations(), 10);
    CHECK(((uintptr_t)p % 64) == 0);
    CHECK_EQ_INT(posix_memalign(&p, 3, 8), EINVAL);
}

TEST(disarmed_counts_nothing)
{
    alloc_count_arm();
    alloc_count_disarm();
    sink = malloc(100);
    free(sink);
    CHECK_EQ_INT(alloc_count_allocations(), 0);
    struct alloc_counts c;
    alloc_count_get(&c);
    CHECK_EQ_INT(c.free, 0);
}

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

TEST(catches_allocations_inside_libc)
{
#if defined(__SANITIZE_ADDRESS__)
    SKIP("under ASan, libc's own allocations (strdup, qsort's buffer) go to ASan's interceptors, not through malloc");
#endif
    struct alloc_counts c;
    alloc_count_arm();
    sink = strdup("inside libc");
    alloc_count_disarm();
    alloc_count_get(&c);
    CHECK(c.malloc >= 1);
    free(sink);

    alloc_count_arm();
    FILE *f = fopen("/proc/self/stat", "r");
    char line[64];
    CHECK(f && fgets(line, sizeof line, f));
    long during_open = alloc_count_allocations();
    if (f) fclose(f);
    alloc_count_disarm();
    alloc_count_get(&c);
    NOTE("fopen+fgets: %ld allocations, fclose: %ld frees", during_open, c.free);
    CHECK(during_open >= 1);
    CHECK(c.free >= 1);

    /* glibc <= 2.36 qsort merge-sorts through a malloc'd buffer for arrays above 1 KiB. */
    enum { N = 100000 };
    static int arr[N];
    for (int i = 0; i < N; i++) arr[i] = (int)((i * 2654435761u) % 1000003u);
    alloc_count_arm();
    qsort(arr, N, sizeof arr[0], cmp_int);
    alloc_count_disarm();
    long q = alloc_count_allocations();
    int sorted = 1;
    for (int i = 1; i < N; i++) if (arr[i - 1] > arr[i]) sorted = 0;
    CHECK(sorted);
    int major = 0, minor = 0;
    sscanf(gnu_get_libc_version(), "%d.%d", &major, &minor);
    NOTE("glibc %s: qsort of %d ints made %ld allocations", gnu_get_libc_version(), N, q);
    if (major == 2 && minor <= 36) CHECK(q >= 1);
}

enum { THREADS = 4, PER_THREAD = 20000 };
static atomic_int go, done;

static void *worker(void *arg)
{
    (void)arg;
    while (!atomic_load(&go)) {}
    for (int i = 0; i < PER_THREAD; i++) {
        void *volatile p = malloc(32);
        free(p);
    }
    atomic_fetch_add(&done, 1);
    return NULL;
}

TEST(counts_exactly_across_threads)
{
#if defined(__SANITIZE_ADDRESS__)
    SKIP("under ASan, its own per-thread bookkeeping frees through free while the threads run");
#endif
    pthread_t t[THREADS];
    for (int i = 0; i < THREADS; i++) CHECK_EQ_INT(pthread_create(&t[i], NULL, worker, NULL), 0);
    alloc_count_arm();
    atomic_store(&go, 1);
    while (atomic_load(&done) < THREADS) {}
    alloc_count_disarm();
    for (int i = 0; i < THREADS; i++) pthread_join(t[i], NULL);
    struct alloc_counts c;
    alloc_count_get(&c);
    CHECK_EQ_INT(c.malloc, THREADS * PER_THREAD);
    CHECK_EQ_INT(c.free, THREADS * PER_THREAD);
}

int main(void)
{
    setvbuf(stdout, NULL, _IONBF, 0);
    RUN(counts_each_entry_point_while_armed);
    RUN(disarmed_counts_nothing);
    RUN(catches_allocations_inside_libc);
    RUN(counts_exactly_across_threads);
    return test_summary();
}
