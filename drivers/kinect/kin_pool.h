/* SPDX-License-Identifier: Apache-2.0 */
/* kin_pool.h — fixed frame slots of one stream, handed producer -> consumer through SPSC rings.
 *
 * n slots of slot_bytes (arena, at init) plus one kin_frame_info each. The event thread (producer)
 * takes a free slot (acquire), fills it through the state machine and pushes its index on the
 * `full` ring (deliver). The consumer thread pops: kin_pool_get keeps the newest full slot and
 * pushes the older ones back on the `free` ring (counted stale: the oldest frames are the ones
 * dropped when the consumer is behind), kin_pool_release pushes the slot it held. Both rings hold
 * n entries, so pushes never fail. When no slot is free the producer gets NULL and the state
 * machine counts frames_no_slot. kin_pool_reset only while neither thread uses the pool.
 * Wake-up: when wake_fd >= 0 (an eventfd, set by the owner after init; kin_dev shares one between
 * its two streams) every delivery adds 1 to it, after the slot is on the full ring, so a consumer
 * blocked in poll() on it wakes with the frame already there (kin_frame_wait).
 * Backpressure (kin_pool_set_backpressure): the producer waits for a free slot instead. */
#ifndef AVB_KIN_POOL_H
#define AVB_KIN_POOL_H
#include <stdatomic.h>
#include <stdint.h>
#include "core/arena.h"
#include "core/ring.h"
#include "kinect/kinect.h"

struct kin_pool {
    uint8_t *mem;
    uint32_t slot_bytes;
    uint32_t n;
    struct kin_frame_info *info;
    int32_t *full_store, *free_store;
    struct avb_ring full, free;
    _Atomic uint32_t stale;
    int wake_fd;            /* -1: nobody to wake */
    _Atomic int backpressure; /* kin_pool_set_backpressure */
    int free_fd;            /* eventfd: a slot was released (backpressure only), -1 none */
};

int kin_pool_init(struct kin_pool *p, uint32_t n, uint32_t slot_bytes, struct avb_arena *a);
void kin_pool_reset(struct kin_pool *p);
/* Producer side. */
uint8_t *kin_pool_acquire(struct kin_pool *p);
void kin_pool_deliver(struct kin_pool *p, uint8_t *buf, const struct kin_frame_info *info);
/* Consumer side: slot index of the newest full frame, or -EAGAIN. */
int kin_pool_get(struct kin_pool *p);
/* Adds 1 to an eventfd (the wake-up of kin_pool_deliver; also used for "device gone"). */
void kin_pool_wake(int fd);
void kin_pool_release(struct kin_pool *p, int slot);
/* Backpressure (a replay at "as fast as taken", never a live Kinect: blocking the event thread
 * there loses what the device sends meanwhile): on, kin_pool_acquire with no free slot waits for
 * the consumer's next release (an eventfd; at most KIN_POOL_WAIT_MS, then NULL as without) and
 * kin_pool_get hands out the oldest full frame, not the newest, so every delivered frame reaches
 * the consumer and none is stale. Off (any thread) wakes a waiting producer at once. The first
 * call on creates the eventfd: 0 or -errno. */
#define KIN_POOL_WAIT_MS 2000
int kin_pool_set_backpressure(struct kin_pool *p, int on);
static inline uint8_t *kin_pool_slot(const struct kin_pool *p, int slot) { return p->mem + (size_t)slot * p->slot_bytes; }
#endif
