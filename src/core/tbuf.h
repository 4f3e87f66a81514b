/* SPDX-License-Identifier: Apache-2.0 */
/* tbuf.h — latest-value triple buffer on C11 atomics (one writer thread, one reader thread).
 *
 * The writer always owns one of three buffers and fills it; avb_tbuf_publish() swaps it with the
 * shared "middle" slot and marks it fresh. The reader's avb_tbuf_acquire() swaps its own buffer with
 * the middle one only when something fresh is there, so the reader always sees the newest complete
 * value and the writer never waits. Intermediate values are overwritten (that is the point: for the
 * newest face set, not for events; use ring.h for those).
 * State word: bits 0-1 middle index, bit 2 fresh. acq_rel exchanges order the buffer contents. */
#ifndef AVB_TBUF_H
#define AVB_TBUF_H
#include <errno.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#define AVB_TBUF_FRESH 4u

struct avb_tbuf {
    void *buf[3];
    _Atomic uint32_t middle; /* index | AVB_TBUF_FRESH */
    uint32_t write_idx;      /* writer-owned */
    uint32_t read_idx;       /* reader-owned */
};

static inline int avb_tbuf_init(struct avb_tbuf *t, void *b0, void *b1, void *b2)
{
    if (!b0 || !b1 || !b2) return -EINVAL;
    t->buf[0] = b0; t->buf[1] = b1; t->buf[2] = b2;
    t->write_idx = 0;
    atomic_init(&t->middle, 1u);
    t->read_idx = 2;
    return 0;
}

/* Writer: the buffer to fill next. */
static inline void *avb_tbuf_write_buf(struct avb_tbuf *t) { return t->buf[t->write_idx]; }

/* Writer: makes the filled buffer the newest value; returns the next buffer to fill. */
static inline void *avb_tbuf_publish(struct avb_tbuf *t)
{
    uint32_t old = atomic_exchange_explicit(&t->middle, t->write_idx | AVB_TBUF_FRESH, memory_order_acq_rel);
    t->write_idx = old & 3u;
    return t->buf[t->write_idx];
}

/* Reader: the newest published buffer, or NULL when nothing new since the last call
 * (*out is then left pointing at the previous value, which stays valid until the next acquire). */
static inline void *avb_tbuf_acquire(struct avb_tbuf *t)
{
    if (!(atomic_load_explicit(&t->middle, memory_order_relaxed) & AVB_TBUF_FRESH)) return NULL;
    uint32_t old = atomic_exchange_explicit(&t->middle, t->read_idx, memory_order_acq_rel);
    t->read_idx = old & 3u;
    return t->buf[t->read_idx];
}

/* Reader: the buffer it holds now (the last acquired value). */
static inline void *avb_tbuf_read_buf(struct avb_tbuf *t) { return t->buf[t->read_idx]; }
#endif
