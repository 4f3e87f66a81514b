/* SPDX-License-Identifier: Apache-2.0 */
/* kin_pool.c — frame slots and their two rings (contract in kin_pool.h). */
#include "kinect/kin_pool.h"
#include "core/clock.h"

#include <errno.h>
#include <poll.h>
#include <stdint.h>
#include <string.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include "core/log.h"

static uint32_t pow2_at_least(uint32_t n) { uint32_t c = 2; while (c < n) c <<= 1; return c; }

int kin_pool_init(struct kin_pool *p, uint32_t n, uint32_t slot_bytes, struct avb_arena *a)
{
    memset(p, 0, sizeof *p);
    p->wake_fd = -1;
    p->free_fd = -1;
    if (n < 2 || n > 64 || !slot_bytes) {
        LOG_E("kinect", "frame pool: %u slots of %u bytes (2..64 slots needed)", n, slot_bytes);
        return -EINVAL;
    }
    uint32_t cap = pow2_at_least(n);
    p->mem = avb_arena_alloc(a, (size_t)n * slot_bytes, 64, "kinect frame slots");
    p->info = AVB_ARENA_NEW(a, struct kin_frame_info, n, "kinect frame info");
    p->full_store = AVB_ARENA_NEW(a, int32_t, cap, "kinect full ring");
    p->free_store = AVB_ARENA_NEW(a, int32_t, cap, "kinect free ring");
    if (!p->mem || !p->info || !p->full_store || !p->free_store) return -ENOMEM;
    p->n = n;
    p->slot_bytes = slot_bytes;
    kin_pool_reset(p);
    return 0;
}

void kin_pool_reset(struct kin_pool *p)
{
    uint32_t cap = pow2_at_least(p->n);
    avb_ring_init(&p->full, p->full_store, sizeof(int32_t), cap);
    avb_ring_init(&p->free, p->free_store, sizeof(int32_t), cap);
    for (int32_t i = 0; i < (int32_t)p->n; i++) avb_ring_push(&p->free, &i);
    atomic_store(&p->stale, 0);
}

/* Backpressure: no free slot, wait for a release (the eventfd is written after the push, so a
 * release between the failed pop and the poll leaves it readable: no wake-up is lost). */
static int wait_free(struct kin_pool *p, int32_t *s)
{
    uint64_t t_end = avb_now_ns() + (uint64_t)KIN_POOL_WAIT_MS * 1000000ull;
    while (atomic_load_explicit(&p->backpressure, memory_order_acquire)) {
        uint64_t now = avb_now_ns();
        if (now >= t_end) return -ETIMEDOUT;
        struct pollfd pf = { p->free_fd, POLLIN, 0 };
        if (poll(&pf, 1, (int)((t_end - now) / 1000000ull) + 1) > 0) {
            uint64_t n;
            ssize_t rd = read(p->free_fd, &n, sizeof n);
            (void)rd;
        }
        if (avb_ring_pop(&p->free, s) == 0) return 0;
    }
    return -EAGAIN;
}

uint8_t *kin_pool_acquire(struct kin_pool *p)
{
    int32_t s;
    if (avb_ring_pop(&p->free, &s) && (p->free_fd < 0 || wait_free(p, &s))) return NULL;
    return kin_pool_slot(p, s);
}

int kin_pool_set_backpressure(struct kin_pool *p, int on)
{
    if (on && p->free_fd < 0) {
        p->free_fd = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
        if (p->free_fd < 0) { int e = errno; LOG_E("kinect", "frame pool: eventfd: %s", strerror(e)); return -e; }
    }
    atomic_store_explicit(&p->backpressure, on ? 1 : 0, memory_order_release);
    if (!on && p->free_fd >= 0) kin_pool_wake(p->free_fd);
    return 0;
}

void kin_pool_deliver(struct kin_pool *p, uint8_t *buf, const struct kin_frame_info *info)
{
    int32_t s = (int32_t)((size_t)(buf - p->mem) / p->slot_bytes);
    p->info[s] = *info;
    p->info[s].t_ready_ns = avb_now_ns(); /* latency figures: frame ready -> consumer done */
    if (avb_ring_push(&p->full, &s)) /* cannot happen: the ring holds every slot */
        LOG_E("kinect", "frame pool: full ring overflow (slot %d)", (int)s);
    if (p->wake_fd >= 0) kin_pool_wake(p->wake_fd);
}

void kin_pool_wake(int fd)
{
    const uint64_t one = 1;
    ssize_t w = write(fd, &one, sizeof one); /* EAGAIN only if the counter is near 2^64: still readable */
    (void)w;
}

int kin_pool_get(struct kin_pool *p)
{
    int32_t s, newest = -1;
    if (atomic_load_explicit(&p->backpressure, memory_order_relaxed)) /* every frame, in order */
        return avb_ring_pop(&p->full, &s) == 0 ? s : -EAGAIN;
    while (avb_ring_pop(&p->full, &s) == 0) {
        if (newest >= 0) {
            avb_ring_push(&p->free, &newest);
            atomic_fetch_add_explicit(&p->stale, 1, memory_order_relaxed);
        }
        newest = s;
    }
    return newest >= 0 ? newest : -EAGAIN;
}

void kin_pool_release(struct kin_pool *p, int slot)
{
    int32_t s = slot;
    if (slot < 0 || (uint32_t)slot >= p->n) { LOG_E("kinect", "frame pool: release of bad slot %d", slot); return; }
    avb_ring_push(&p->free, &s);
    if (p->free_fd >= 0 && atomic_load_explicit(&p->backpressure, memory_order_relaxed)) kin_pool_wake(p->free_fd);
}
