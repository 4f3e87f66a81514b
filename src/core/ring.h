/* SPDX-License-Identifier: Apache-2.0 */
/* ring.h — bounded single-producer / single-consumer ring of fixed-size elements on C11 atomics.
 *
 * Contract: exactly one thread pushes and exactly one thread pops. Capacity is a power of two; head
 * (written only by the producer) and tail (written only by the consumer) run freely and are masked on
 * access, so all N slots are usable: empty when head == tail, full when head - tail == N.
 * The producer publishes a slot with a release store of head after writing it; the consumer reads
 * head with acquire before reading the slot, and releases tail after it is done (mirror image), so a
 * slot is never overwritten while it is read. Each index sits on its own 64-byte line, and each side
 * caches the other side's index to cut coherence traffic.
 * Elements are copied (keep them small: frame handles, not frames). Storage comes from the caller. */
#ifndef AVB_RING_H
#define AVB_RING_H
#include <errno.h>
#include <stdalign.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

struct avb_ring {
    alignas(64) _Atomic uint32_t head; /* producer-owned */
    uint32_t tail_cache;               /* producer's last view of tail */
    alignas(64) _Atomic uint32_t tail; /* consumer-owned */
    uint32_t head_cache;               /* consumer's last view of head */
    alignas(64) uint8_t *slots;
    uint32_t mask;
    uint32_t elem_size;
};

/* capacity must be a power of two >= 2; storage holds capacity * elem_size bytes. */
static inline int avb_ring_init(struct avb_ring *r, void *storage, uint32_t elem_size, uint32_t capacity)
{
    if (capacity < 2 || (capacity & (capacity - 1)) || !storage || !elem_size) return -EINVAL;
    atomic_init(&r->head, 0);
    atomic_init(&r->tail, 0);
    r->tail_cache = r->head_cache = 0;
    r->slots = storage;
    r->mask = capacity - 1;
    r->elem_size = elem_size;
    return 0;
}

/* Producer: 0, or -EAGAIN when full (the caller decides: drop and count). */
static inline int avb_ring_push(struct avb_ring *r, const void *elem)
{
    uint32_t h = atomic_load_explicit(&r->head, memory_order_relaxed);
    if (h - r->tail_cache > r->mask) {
        r->tail_cache = atomic_load_explicit(&r->tail, memory_order_acquire);
        if (h - r->tail_cache > r->mask) return -EAGAIN;
    }
    memcpy(r->slots + (size_t)(h & r->mask) * r->elem_size, elem, r->elem_size);
    atomic_store_explicit(&r->head, h + 1, memory_order_release);
    return 0;
}

/* Consumer: 0, or -EAGAIN when empty. */
static inline int avb_ring_pop(struct avb_ring *r, void *elem)
{
    uint32_t t = atomic_load_explicit(&r->tail, memory_order_relaxed);
    if (t == r->head_cache) {
        r->head_cache = atomic_load_explicit(&r->head, memory_order_acquire);
        if (t == r->head_cache) return -EAGAIN;
    }
    memcpy(elem, r->slots + (size_t)(t & r->mask) * r->elem_size, r->elem_size);
    atomic_store_explicit(&r->tail, t + 1, memory_order_release);
    return 0;
}

/* Approximate fill level, for statistics only (either side may move meanwhile). */
static inline uint32_t avb_ring_count(struct avb_ring *r)
{
    return atomic_load_explicit(&r->head, memory_order_acquire) -
           atomic_load_explicit(&r->tail, memory_order_acquire);
}
#endif
