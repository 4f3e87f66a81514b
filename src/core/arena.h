/* SPDX-License-Identifier: Apache-2.0 */
/* arena.h — the one allocator of the steady state: a bump arena over memory obtained at init.
 *
 * All pools (frame buffers, rings, per-face state) are carved from an arena while the process starts;
 * then avb_arena_seal() forbids further carving, so an allocation after init fails loudly (-ENOMEM and
 * an error log naming the caller's tag) instead of silently growing. Nothing is ever freed piecewise;
 * avb_arena_reset() drops everything at shutdown or between test cases.
 * Limits: not thread-safe (init runs on one thread); alignment must be a power of two <= 4096
 * (0 means 16; anything else is refused with an error log and NULL). */
#ifndef AVB_ARENA_H
#define AVB_ARENA_H
#include <stddef.h>
#include <stdint.h>

struct avb_arena {
    uint8_t *base;
    size_t size;
    size_t used;
    size_t high_water;
    int sealed;
    const char *name;
};

/* Uses caller memory (static array or one mmap/malloc made at init). */
void avb_arena_init(struct avb_arena *a, const char *name, void *mem, size_t size);
/* Returns zeroed, aligned memory or NULL (logged) when exhausted or sealed. */
void *avb_arena_alloc(struct avb_arena *a, size_t size, size_t align, const char *tag);
void avb_arena_seal(struct avb_arena *a);
void avb_arena_reset(struct avb_arena *a);
static inline size_t avb_arena_free_bytes(const struct avb_arena *a) { return a->size - a->used; }

/* Memory for an arena: one private anonymous mapping of at least `size` bytes, 2 MiB aligned and
 * marked for transparent huge pages (madvise: with THP in "madvise" or "always" mode the large
 * read-mostly tables — the landmark leaves, 33 MB read at random — need 17 TLB entries instead of
 * 8,000). Not prefaulted as a whole: avb_arena_alloc zeroes every block it carves, so each page
 * carved at init is written then and none faults in the loop, while the slack of the sizing (never
 * carved) is never touched and costs no resident memory. Returns NULL (logged) on failure;
 * *mapped gets the mapping's size for avb_arena_unmap. Init time only. */
void *avb_arena_map(size_t size, size_t *mapped);
void avb_arena_unmap(void *mem, size_t mapped);

#define AVB_ARENA_NEW(a, type, n, tag) ((type *)avb_arena_alloc((a), sizeof(type) * (size_t)(n), _Alignof(type), (tag)))
#endif
