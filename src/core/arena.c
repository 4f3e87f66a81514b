/* SPDX-License-Identifier: Apache-2.0 */
#include "core/arena.h"
#include "core/log.h"
#include <errno.h>
#include <string.h>
#include <sys/mman.h>

void avb_arena_init(struct avb_arena *a, const char *name, void *mem, size_t size)
{
    a->base = mem;
    a->size = size;
    a->used = 0;
    a->high_water = 0;
    a->sealed = 0;
    a->name = name ? name : "arena";
}

void *avb_arena_alloc(struct avb_arena *a, size_t size, size_t align, const char *tag)
{
    if (a->sealed) {
        LOG_E("arena", "%s: allocation of %zu bytes for %s after init (arena sealed)", a->name, size,
              tag ? tag : "?");
        return NULL;
    }
    if (align == 0) align = 16;
    if ((align & (align - 1)) || align > 4096) {
        LOG_E("arena", "%s: alignment %zu for %s is not a power of two <= 4096", a->name, align, tag ? tag : "?");
        return NULL;
    }
    uintptr_t p = (uintptr_t)a->base + a->used;
    uintptr_t aligned = (p + align - 1) & ~(uintptr_t)(align - 1);
    size_t need = (size_t)(aligned - p) + size;
    if (need > a->size - a->used) {
        LOG_E("arena", "%s: out of memory for %s: %zu bytes wanted, %zu free of %zu", a->name,
              tag ? tag : "?", size, a->size - a->used, a->size);
        return NULL;
    }
    a->used += need;
    if (a->used > a->high_water) a->high_water = a->used;
    memset((void *)aligned, 0, size);
    return (void *)aligned;
}

void avb_arena_seal(struct avb_arena *a) { a->sealed = 1; }

void avb_arena_reset(struct avb_arena *a)
{
    a->used = 0;
    a->sealed = 0;
}

#define HUGE_PAGE (2u << 20)

void *avb_arena_map(size_t size, size_t *mapped)
{
    size_t len = (size + HUGE_PAGE - 1) & ~(size_t)(HUGE_PAGE - 1);
    uint8_t *raw = mmap(NULL, len + HUGE_PAGE, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED) {
        LOG_E("arena", "cannot map %zu MiB: %s", len >> 20, strerror(errno));
        return NULL;
    }
    /* keep the 2 MiB-aligned part only, so every huge page of it can be a huge page */
    uint8_t *mem = (uint8_t *)(((uintptr_t)raw + HUGE_PAGE - 1) & ~(uintptr_t)(HUGE_PAGE - 1));
    if (mem > raw) munmap(raw, (size_t)(mem - raw));
    if (mem + len < raw + len + HUGE_PAGE) munmap(mem + len, (size_t)(raw + len + HUGE_PAGE - (mem + len)));
#ifdef MADV_HUGEPAGE
    madvise(mem, len, MADV_HUGEPAGE); /* a hint: refused (no THP) it changes nothing else */
#endif
    /* no prefault here: avb_arena_alloc zeroes what it hands out, which faults every carved page in
     * at init; the part never carved (sizing slack) is never touched, so it costs no memory */
    *mapped = len;
    return mem;
}

void avb_arena_unmap(void *mem, size_t mapped)
{
    if (mem) munmap(mem, mapped);
}
