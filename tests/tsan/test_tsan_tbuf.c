/* SPDX-License-Identifier: Apache-2.0 */
/* Triple buffer under ThreadSanitizer: a writer publishes structs whose fields all equal a counter;
 * the reader never sees a torn struct, never sees the counter go backwards, and ends on the last
 * value. A reader that peeks at the shared slot without acquiring it must be caught. */
#include "../support/test.h"
#include "tsan_support.h"
#include "core/tbuf.h"
#include <pthread.h>
#include <stdatomic.h>

#define FIELDS 32
struct snap { uint64_t v[FIELDS]; };

struct run {
    struct avb_tbuf t;
    struct snap b[3];
    long n;
    long reads, torn, backwards, repeats;
    uint64_t last;
    int racy;
};

static void *writer(void *arg)
{
    struct run *u = arg;
    struct snap *w = avb_tbuf_write_buf(&u->t);
    for (long c = 1; c <= u->n; c++) {
        for (int i = 0; i < FIELDS; i++) w->v[i] = (uint64_t)c;
        w = avb_tbuf_publish(&u->t);
        if ((c & 255) == 0) sched_yield(); /* let the reader interleave on a loaded machine */
    }
    return NULL;
}

static int check_snap(struct run *u, const struct snap *s)
{
    for (int i = 1; i < FIELDS; i++)
        if (s->v[i] != s->v[0]) { u->torn++; return -1; }
    return 0;
}

static void *reader(void *arg)
{
    struct run *u = arg;
    while (u->last < (uint64_t)u->n) {
        const struct snap *s;
        if (u->racy) { /* broken: reads whatever buffer is in the middle slot, not owned by the reader */
            s = u->t.buf[atomic_load_explicit(&u->t.middle, memory_order_relaxed) & 3u];
            if (s->v[0] == u->last) { sched_yield(); continue; }
        } else {
            s = avb_tbuf_acquire(&u->t);
            if (!s) { sched_yield(); continue; }
        }
        u->reads++;
        if (check_snap(u, s)) continue;
        if (s->v[0] < u->last) u->backwards++;
        else if (s->v[0] == u->last) u->repeats++; /* acquire returns only fresh values */
        u->last = s->v[0];
        if (!u->racy && check_snap(u, s)) continue; /* still intact while we hold it */
    }
    return NULL;
}

static void run_tbuf(struct run *u)
{
    memset(u->b, 0, sizeof u->b);
    CHECK_EQ_INT(avb_tbuf_init(&u->t, &u->b[0], &u->b[1], &u->b[2]), 0);
    pthread_t w, r;
    CHECK_EQ_INT(pthread_create(&r, NULL, reader, u), 0);
    CHECK_EQ_INT(pthread_create(&w, NULL, writer, u), 0);
    pthread_join(w, NULL);
    pthread_join(r, NULL);
}

static struct run u;

TEST(tsan_catches_an_unowned_read)
{
    CHECK(tsan_expect_race("/proc/self/exe", "--racy"));
}

TEST(reader_never_sees_torn_or_older_values)
{
    memset(&u, 0, sizeof u);
    u.n = tsan_scaled(2000000);
    run_tbuf(&u);
    NOTE("%ld values published, %ld read", u.n, u.reads);
    CHECK_EQ_INT(u.torn, 0);
    CHECK_EQ_INT(u.backwards, 0);
    CHECK_EQ_INT(u.repeats, 0);
    CHECK_EQ_INT(u.last, u.n); /* the newest value always reaches the reader */
    CHECK(u.reads > 1 && u.reads <= u.n);
    CHECK(avb_tbuf_acquire(&u.t) == NULL); /* nothing fresh after the last one */
    const struct snap *held = avb_tbuf_read_buf(&u.t);
    CHECK_EQ_INT(held->v[FIELDS - 1], u.n);
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--racy")) {
        memset(&u, 0, sizeof u);
        u.n = 200000;
        u.racy = 1;
        run_tbuf(&u);
        return 0; /* TSAN did not notice: the parent case fails */
    }
    RUN(tsan_catches_an_unowned_read); /* first: fork before this process has threads */
    RUN(reader_never_sees_torn_or_older_values);
    return test_summary();
}
