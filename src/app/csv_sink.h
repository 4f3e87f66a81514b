/* SPDX-License-Identifier: Apache-2.0 */
/* csv_sink.h — text rows from the processing thread to a file, on a writer thread of their own.
 *
 *   struct csv_sink *k; csv_sink_open("au.csv", arena, 64, &k);     (init: OUT.tmp created)
 *   csv_sink_push(k, row, len);                                      (processing thread, per row)
 *   csv_sink_close(k);                                               (end: flushed, renamed to OUT)
 *
 * The processing thread only copies the row into a slot of an SPSC ring (core/ring.h) and posts a
 * semaphore; the writer thread does the write(2) calls, so a slow disk never stalls the loop. When
 * the ring is full the row is dropped and counted (csv_sink_dropped), never waited for. The file is
 * written as OUT.tmp and renamed to OUT at close, so a crash never leaves a half file under the
 * final name. Memory: slots x CSV_SINK_ROW_MAX bytes from the arena at open; no allocation later.
 * Errors: -errno from open/write (logged with the path); a write error stops the writer and is
 * returned by csv_sink_close. */
#ifndef AVB_CSV_SINK_H
#define AVB_CSV_SINK_H
#include <stddef.h>
#include <stdint.h>
#include "core/arena.h"

#define CSV_SINK_ROW_MAX 8192
#define CSV_SINK_PATH_MAX 512

struct csv_sink;
/* slots: a power of two >= 2. The header line is written first, synchronously. */
int csv_sink_open(const char *path, const char *header, struct avb_arena *a, uint32_t slots, struct csv_sink **out);
/* 0, -ENOSPC (ring full: dropped and counted) or -E2BIG (row longer than CSV_SINK_ROW_MAX). */
int csv_sink_push(struct csv_sink *k, const char *row, size_t len);
uint32_t csv_sink_dropped(const struct csv_sink *k);
uint32_t csv_sink_rows(const struct csv_sink *k);
/* Drains the ring, closes and renames. 0 or the first write error. k may be NULL. */
int csv_sink_close(struct csv_sink *k);
#endif
