/* SPDX-License-Identifier: Apache-2.0 */
/* test_kin_pool.c — the frame pool of a device's stream (kin_priv.h, kin_dev.c). Without
 * backpressure a slow consumer gets the newest frame, the older ones are counted stale and go back
 * to the free ring, and a released slot can be taken again. With backpressure
 * (kin_pool_set_backpressure) a producer with no free slot waits for the consumer's release instead
 * of dropping, the consumer gets every frame oldest first (none stale), and turning it off frees a
 * waiting producer at once. Links the fake USB backend: the pool lives in the device's file. */
#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "../support/test.h"
#include "core/arena.h"
#include "core/clock.h"
#include "kinect/kin_priv.h"

#define SLOTS 3
#define FRAMES 200
static uint8_t mem[1 << 16];

static void pool_new(struct kin_pool *p, struct avb_arena *a)
{
    avb_arena_init(a, "pool test", mem, sizeof mem);
    CHECK_EQ_INT(kin_pool_init(p, SLOTS, 64, a), 0);
}

static void deliver(struct kin_pool *p, uint8_t *buf, uint32_t seq)
{
    struct kin_frame_info info;
    memset(&info, 0, sizeof info);
    info.frame_seq = seq;
    memcpy(buf, &seq, sizeof seq);
    kin_pool_deliver(p, buf, &info, info.frame_seq);
}

TEST(without_backpressure_the_newest_frame_wins)
{
    struct avb_arena a;
    struct kin_pool p;
    pool_new(&p, &a);
    for (uint32_t i = 0; i < SLOTS; i++) deliver(&p, kin_pool_acquire(&p), i);
    CHECK(kin_pool_acquire(&p) == NULL); /* no free slot: the producer would count no_slot */
    int s = kin_pool_get(&p);
    CHECK(s >= 0);
    uint32_t seq;
    memcpy(&seq, kin_pool_slot(&p, s), sizeof seq);
    CHECK_EQ_INT(seq, SLOTS - 1);                   /* the newest */
    CHECK_EQ_INT(p.info[s].frame_seq, SLOTS - 1);   /* its info travelled with it */
    CHECK_EQ_INT(atomic_load(&p.stale), SLOTS - 1); /* the older ones dropped */
    CHECK_EQ_INT(kin_pool_get(&p), -EAGAIN);
    uint8_t *b = kin_pool_acquire(&p);              /* a stale slot, not the one held */
    CHECK(b != NULL && b != kin_pool_slot(&p, s));
    kin_pool_release(&p, s);
    for (uint32_t i = 1; i < SLOTS; i++) CHECK(kin_pool_acquire(&p) != NULL);
    CHECK(kin_pool_acquire(&p) == NULL);
}

struct prod { struct kin_pool *p; atomic_int done, nulls; };
static void *producer(void *arg)
{
    struct prod *pr = arg;
    for (uint32_t i = 0; i < FRAMES; i++) {
        uint8_t *b = kin_pool_acquire(pr->p);
        if (!b) { atomic_fetch_add(&pr->nulls, 1); continue; }
        deliver(pr->p, b, i);
    }
    atomic_store(&pr->done, 1);
    return NULL;
}

TEST(backpressure_hands_every_frame_to_a_slow_consumer_in_order)
{
    struct avb_arena a;
    struct kin_pool p;
    pool_new(&p, &a);
    CHECK_EQ_INT(kin_pool_set_backpressure(&p, 1), 0);
    struct prod pr = { &p, 0, 0 };
    pthread_t th;
    CHECK_EQ_INT(pthread_create(&th, NULL, producer, &pr), 0);
    uint32_t want = 0, wrong = 0;
    uint64_t t_end = avb_now_ns() + 20000000000ull;
    while (want < FRAMES && avb_now_ns() < t_end) {
        int s = kin_pool_get(&p);
        if (s < 0) { usleep(100); continue; }
        uint32_t seq;
        memcpy(&seq, kin_pool_slot(&p, s), sizeof seq);
        wrong += seq != want;
        want++;
        if (want % 16 == 0) usleep(2000); /* slower than the producer now and then */
        kin_pool_release(&p, s);
    }
    pthread_join(th, NULL);
    CHECK_EQ_INT(want, FRAMES);
    CHECK_EQ_INT(wrong, 0);
    CHECK_EQ_INT(atomic_load(&pr.nulls), 0);
    CHECK_EQ_INT(atomic_load(&p.stale), 0);
    close(p.free_fd);
}

static void *one_acquire(void *arg)
{
    struct prod *pr = arg;
    if (!kin_pool_acquire(pr->p)) atomic_fetch_add(&pr->nulls, 1);
    atomic_store(&pr->done, 1);
    return NULL;
}

TEST(turning_backpressure_off_frees_a_waiting_producer)
{
    struct avb_arena a;
    struct kin_pool p;
    pool_new(&p, &a);
    CHECK_EQ_INT(kin_pool_set_backpressure(&p, 1), 0);
    for (uint32_t i = 0; i < SLOTS; i++) deliver(&p, kin_pool_acquire(&p), i);
    struct prod pr = { &p, 0, 0 };
    pthread_t th;
    uint64_t t0 = avb_now_ns();
    CHECK_EQ_INT(pthread_create(&th, NULL, one_acquire, &pr), 0);
    usleep(50000);
    CHECK_EQ_INT(atomic_load(&pr.done), 0); /* waiting for a slot */
    kin_pool_set_backpressure(&p, 0);
    pthread_join(th, NULL);
    CHECK_EQ_INT(atomic_load(&pr.nulls), 1);
    CHECK((avb_now_ns() - t0) / 1000000ull < KIN_POOL_WAIT_MS); /* freed, not timed out */
    close(p.free_fd);
}

int main(void)
{
    RUN(without_backpressure_the_newest_frame_wins);
    RUN(backpressure_hands_every_frame_to_a_slow_consumer_in_order);
    RUN(turning_backpressure_off_frees_a_waiting_producer);
    return test_summary();
}
