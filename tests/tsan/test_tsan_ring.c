/* SPDX-License-Identifier: Apache-2.0 */
/* SPSC ring under ThreadSanitizer: real producer and consumer threads move millions of sequenced
 * elements through small rings (so it is full and empty all the time); none lost, none duplicated,
 * order kept, payload intact, indices wrapping past 2^32. A relaxed-publish variant must be caught. */
#include "../support/test.h"
#include "tsan_support.h"
#include "core/ring.h"
#include <pthread.h>
#include <stdatomic.h>

struct elem {
    uint64_t seq;
    uint64_t check; /* seq * odd constant: a torn or stale copy does not match */
    uint32_t tag[2];
};
#define CHECK_MUL 0x9E3779B97F4A7C15ull

struct run {
    struct avb_ring ring;
    long n;
    long fulls, empties;      /* EAGAIN counts, each owned by one thread */
    long lost_or_dup, torn;   /* consumer-owned error counts */
    uint64_t first_bad;
    int racy;                 /* use the broken relaxed variant */
};

/* The deliberately broken ring: publishes head with a relaxed store, so the slot contents are not
 * ordered before it. It usually works on x86; TSAN must still report it. */
static int racy_push(struct avb_ring *r, const void *e)
{
    uint32_t h = atomic_load_explicit(&r->head, memory_order_relaxed);
    if (h - atomic_load_explicit(&r->tail, memory_order_relaxed) > r->mask) return -EAGAIN;
    memcpy(r->slots + (size_t)(h & r->mask) * r->elem_size, e, r->elem_size);
    atomic_store_explicit(&r->head, h + 1, memory_order_relaxed);
    return 0;
}
static int racy_pop(struct avb_ring *r, void *e)
{
    uint32_t t = atomic_load_explicit(&r->tail, memory_order_relaxed);
    if (t == atomic_load_explicit(&r->head, memory_order_relaxed)) return -EAGAIN;
    memcpy(e, r->slots + (size_t)(t & r->mask) * r->elem_size, r->elem_size);
    atomic_store_explicit(&r->tail, t + 1, memory_order_relaxed);
    return 0;
}

static void *producer(void *arg)
{
    struct run *u = arg;
    for (long i = 0; i < u->n; i++) {
        struct elem e = { (uint64_t)i, (uint64_t)i * CHECK_MUL, { (uint32_t)i, ~(uint32_t)i } };
        while ((u->racy ? racy_push(&u->ring, &e) : avb_ring_push(&u->ring, &e)) == -EAGAIN) {
            u->fulls++;
            if ((u->fulls & 7) == 0) sched_yield();
        }
    }
    return NULL;
}

static void *consumer(void *arg)
{
    struct run *u = arg;
    uint64_t expect = 0;
    while ((long)expect < u->n) {
        struct elem e;
        if ((u->racy ? racy_pop(&u->ring, &e) : avb_ring_pop(&u->ring, &e)) == -EAGAIN) {
            u->empties++;
            if ((u->empties & 7) == 0) sched_yield();
            continue;
        }
        if (e.check != e.seq * CHECK_MUL || e.tag[0] != (uint32_t)e.seq || e.tag[1] != ~(uint32_t)e.seq) {
            if (!u->torn && !u->lost_or_dup) u->first_bad = expect;
            u->torn++;
        } else if (e.seq != expect) {
            if (!u->torn && !u->lost_or_dup) u->first_bad = expect;
            u->lost_or_dup++;
            expect = e.seq; /* resynchronise to count further errors separately */
        }
        expect++;
    }
    return NULL;
}

/* start: initial value of both indices (near 2^32 to cross the wrap during the run). */
static void run_ring(struct run *u, void *storage, uint32_t capacity, uint32_t start)
{
    CHECK_EQ_INT(avb_ring_init(&u->ring, storage, sizeof(struct elem), capacity), 0);
    atomic_store(&u->ring.head, start);
    atomic_store(&u->ring.tail, start);
    u->ring.tail_cache = u->ring.head_cache = start;
    pthread_t p, c;
    CHECK_EQ_INT(pthread_create(&c, NULL, consumer, u), 0);
    CHECK_EQ_INT(pthread_create(&p, NULL, producer, u), 0);
    pthread_join(p, NULL);
    pthread_join(c, NULL);
}

static struct elem storage[1024];

TEST(tsan_catches_a_relaxed_publish)
{
    CHECK(tsan_expect_race("/proc/self/exe", "--racy"));
}

TEST(two_million_through_8_slots)
{
    struct run u = { .n = tsan_scaled(2000000) };
    run_ring(&u, storage, 8, 0);
    NOTE("%ld elements, %ld full and %ld empty retries", u.n, u.fulls, u.empties);
    CHECK_EQ_INT(u.lost_or_dup, 0);
    CHECK_EQ_INT(u.torn, 0);
    if (u.lost_or_dup || u.torn) NOTE("first bad element near %llu", (unsigned long long)u.first_bad);
    CHECK(u.fulls > 0 && u.empties > 0); /* both races were exercised */
    struct elem e;
    CHECK_EQ_INT(avb_ring_pop(&u.ring, &e), -EAGAIN);
    CHECK_EQ_INT(avb_ring_count(&u.ring), 0);
}

TEST(indices_wrap_past_2_32_under_load)
{
    struct run u = { .n = tsan_scaled(1000000) };
    run_ring(&u, storage, 2, UINT32_MAX - 5000); /* the wrap happens after 5000 elements */
    NOTE("%ld elements through 2 slots across the index wrap, %ld full, %ld empty", u.n, u.fulls, u.empties);
    CHECK_EQ_INT(u.lost_or_dup, 0);
    CHECK_EQ_INT(u.torn, 0);
    CHECK(atomic_load(&u.ring.head) < 5000u + (uint32_t)u.n); /* it did wrap */
}

TEST(one_million_through_1024_slots)
{
    struct run u = { .n = tsan_scaled(1000000) };
    run_ring(&u, storage, 1024, 0);
    NOTE("%ld elements, %ld full and %ld empty retries", u.n, u.fulls, u.empties);
    CHECK_EQ_INT(u.lost_or_dup, 0);
    CHECK_EQ_INT(u.torn, 0);
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--racy")) {
        struct run u = { .n = 200000, .racy = 1 };
        run_ring(&u, storage, 8, 0);
        return 0; /* TSAN did not notice: the parent case fails */
    }
    RUN(tsan_catches_a_relaxed_publish); /* first: fork before this process has threads */
    RUN(two_million_through_8_slots);
    RUN(indices_wrap_past_2_32_under_load);
    RUN(one_million_through_1024_slots);
    return test_summary();
}
