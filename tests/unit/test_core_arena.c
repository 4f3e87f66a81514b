/* SPDX-License-Identifier: Apache-2.0 */
#include "../support/test.h"
#include "core/arena.h"
#include "core/tbuf.h"

static _Alignas(64) unsigned char mem[4096];
static _Alignas(4096) unsigned char big[8192];

TEST(arena_aligns_and_zeroes)
{
    struct avb_arena a;
    avb_arena_init(&a, "t", mem, sizeof mem);
    memset(mem, 0xAB, sizeof mem);
    char *p = avb_arena_alloc(&a, 3, 1, "p");
    double *d = AVB_ARENA_NEW(&a, double, 4, "d");
    CHECK(p && d);
    CHECK(((uintptr_t)d % _Alignof(double)) == 0);
    CHECK(p[0] == 0 && p[2] == 0 && d[3] == 0.0);
}

TEST(arena_refuses_when_full_or_sealed)
{
    struct avb_arena a;
    avb_arena_init(&a, "t", mem, sizeof mem);
    CHECK(avb_arena_alloc(&a, 4000, 16, "big") != NULL);
    CHECK(avb_arena_alloc(&a, 200, 16, "too much") == NULL);
    avb_arena_reset(&a);
    avb_arena_seal(&a);
    CHECK(avb_arena_alloc(&a, 8, 8, "after seal") == NULL);
}

TEST(arena_refuses_bad_alignment)
{
    struct avb_arena a;
    avb_arena_init(&a, "t", big, sizeof big);
    CHECK(avb_arena_alloc(&a, 8, 3, "odd") == NULL);
    CHECK(avb_arena_alloc(&a, 8, 8192, "huge") == NULL);
    char *p = avb_arena_alloc(&a, 1, 1, "byte");
    void *q = avb_arena_alloc(&a, 8, 0, "default");
    CHECK(p && q && ((uintptr_t)q % 16) == 0);
    void *r = avb_arena_alloc(&a, 8, 4096, "page");
    CHECK(r && ((uintptr_t)r % 4096) == 0);
    CHECK(a.high_water == a.used && a.used <= sizeof big);
}

TEST(tbuf_reader_sees_newest_only)
{
    int b[3] = { 0, 0, 0 };
    struct avb_tbuf t;
    CHECK_EQ_INT(avb_tbuf_init(&t, &b[0], &b[1], &b[2]), 0);
    CHECK(avb_tbuf_acquire(&t) == NULL);
    int *w = avb_tbuf_write_buf(&t);
    *w = 1; w = avb_tbuf_publish(&t);
    *w = 2; w = avb_tbuf_publish(&t);
    int *r = avb_tbuf_acquire(&t);
    CHECK(r && *r == 2);
    CHECK(avb_tbuf_acquire(&t) == NULL);
    *w = 3; avb_tbuf_publish(&t);
    r = avb_tbuf_acquire(&t);
    CHECK(r && *r == 3);
}

int main(void)
{
    RUN(arena_aligns_and_zeroes);
    RUN(arena_refuses_when_full_or_sealed);
    RUN(arena_refuses_bad_alignment);
    RUN(tbuf_reader_sees_newest_only);
    return test_summary();
}
