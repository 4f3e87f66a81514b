/* SPDX-License-Identifier: Apache-2.0 */
#include "app/csv_sink.h"
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <semaphore.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>
#include "core/log.h"
#include "core/ring.h"

#define M "csv"

struct csv_row {
    uint32_t len;
    char text[CSV_SINK_ROW_MAX];
};

struct csv_sink {
    char path[CSV_SINK_PATH_MAX], tmp[CSV_SINK_PATH_MAX + 8];
    int fd;
    struct avb_ring ring;
    struct csv_row *stage;     /* producer side: the row being pushed */
    struct csv_row *take;      /* consumer side: the row being written */
    sem_t ready;
    pthread_t th;
    int started;
    _Atomic int stop;
    _Atomic int error;
    _Atomic uint32_t dropped, rows;
};

static int write_all(int fd, const char *p, size_t n)
{
    while (n) {
        ssize_t w = write(fd, p, n);
        if (w < 0) {
            if (errno == EINTR) continue;
            return -errno;
        }
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

static void drain(struct csv_sink *k)
{
    while (avb_ring_pop(&k->ring, k->take) == 0) {
        if (atomic_load(&k->error)) continue; /* after a write error: discard, the error is reported */
        int e = write_all(k->fd, k->take->text, k->take->len);
        if (e) {
            atomic_store(&k->error, e);
            LOG_E(M, "%s: write: %s", k->tmp, strerror(-e));
        } else {
            atomic_fetch_add(&k->rows, 1);
        }
    }
}

static void *writer_main(void *arg)
{
    struct csv_sink *k = arg;
    for (;;) {
        while (sem_wait(&k->ready) != 0 && errno == EINTR) {}
        drain(k);
        if (atomic_load_explicit(&k->stop, memory_order_acquire)) break;
    }
    drain(k);
    return NULL;
}

int csv_sink_open(const char *path, const char *header, struct avb_arena *a, uint32_t slots, struct csv_sink **out)
{
    *out = NULL;
    struct csv_sink *k = AVB_ARENA_NEW(a, struct csv_sink, 1, "csv sink");
    struct csv_row *rows = AVB_ARENA_NEW(a, struct csv_row, (size_t)slots + 2, "csv rows");
    if (!k || !rows) return -ENOMEM;
    memset(k, 0, sizeof *k);
    if (snprintf(k->path, sizeof k->path, "%s", path) >= (int)sizeof k->path) {
        LOG_E(M, "%s: path longer than %d characters", path, CSV_SINK_PATH_MAX - 1);
        return -ENAMETOOLONG;
    }
    snprintf(k->tmp, sizeof k->tmp, "%s.tmp", path);
    int e = avb_ring_init(&k->ring, rows, sizeof(struct csv_row), slots);
    if (e) { LOG_E(M, "%s: %u slots: want a power of two >= 2", path, slots); return e; }
    k->stage = &rows[slots];
    k->take = &rows[slots + 1];
    k->fd = open(k->tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (k->fd < 0) { e = -errno; LOG_E(M, "%s: %s", k->tmp, strerror(errno)); return e; }
    if (header && (e = write_all(k->fd, header, strlen(header))) != 0) {
        LOG_E(M, "%s: write: %s", k->tmp, strerror(-e));
        close(k->fd);
        unlink(k->tmp);
        return e;
    }
    if (sem_init(&k->ready, 0, 0) != 0 || (e = pthread_create(&k->th, NULL, writer_main, k)) != 0) {
        close(k->fd);
        unlink(k->tmp);
        return -EAGAIN;
    }
    k->started = 1;
    *out = k;
    return 0;
}

int csv_sink_push(struct csv_sink *k, const char *row, size_t len)
{
    if (len > CSV_SINK_ROW_MAX) { atomic_fetch_add(&k->dropped, 1); return -E2BIG; }
    k->stage->len = (uint32_t)len;
    memcpy(k->stage->text, row, len);
    if (avb_ring_push(&k->ring, k->stage) != 0) { atomic_fetch_add(&k->dropped, 1); return -ENOSPC; }
    sem_post(&k->ready); /* async-signal-safe, allocation-free */
    return 0;
}

uint32_t csv_sink_dropped(const struct csv_sink *k) { return atomic_load(&((struct csv_sink *)k)->dropped); }
uint32_t csv_sink_rows(const struct csv_sink *k) { return atomic_load(&((struct csv_sink *)k)->rows); }

int csv_sink_close(struct csv_sink *k)
{
    if (!k || !k->started) return 0;
    atomic_store_explicit(&k->stop, 1, memory_order_release);
    sem_post(&k->ready);
    pthread_join(k->th, NULL);
    k->started = 0;
    sem_destroy(&k->ready);
    int e = atomic_load(&k->error);
    if (!e && fsync(k->fd) != 0) e = -errno;
    if (close(k->fd) != 0 && !e) e = -errno;
    if (!e && rename(k->tmp, k->path) != 0) e = -errno;
    if (e) {
        LOG_E(M, "%s: %s (the rows so far are in %s)", k->path, strerror(-e), k->tmp);
        return e;
    }
    if (k->dropped) LOG_W(M, "%s: %u rows written, %u dropped (the writer fell behind)", k->path, k->rows, k->dropped);
    else LOG_I(M, "%s: %u rows", k->path, k->rows);
    return 0;
}
