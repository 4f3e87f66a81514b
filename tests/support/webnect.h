/* SPDX-License-Identifier: Apache-2.0 */
/* webnect.h — the real Kinect frames of the shared data (kinect/webnect/ under test_shared_data():
 * depth.11bit.raw 422,400 bytes, infrared.10bit.raw 390,400, bayer.raw 307,200) for the driver,
 * decode and capture tests, and the figures of its depth frame those tests check.
 *
 *   const char *dir = test_shared_data(); if (!dir) SKIP(...);
 *   uint8_t *d = test_webnect_read(dir, "depth.11bit.raw", 422400);     (NULL: SKIP; free(d))
 *   struct test_depth_span s = test_depth11_span(px, 640 * 480);
 *   CHECK_EQ_INT(s.none, 20258); CHECK_EQ_INT(s.lo, 812); CHECK_EQ_INT(s.hi, 1018);
 *
 * test_webnect_read: a heap copy of exactly want bytes, NULL when the file is absent or of another
 * size. test_depth11_span: the pixels without a reading (2047) and the smallest and largest of the
 * others (lo 2047, hi 0 when there are none). Header only. */
#ifndef TESTS_WEBNECT_H
#define TESTS_WEBNECT_H
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

static inline uint8_t *test_webnect_read(const char *dir, const char *name, size_t want)
{
    char path[4200];
    if (snprintf(path, sizeof path, "%s/kinect/webnect/%s", dir, name) >= (int)sizeof path) return NULL;
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    uint8_t *b = malloc(want + 1);
    size_t n = b ? fread(b, 1, want + 1, f) : 0;
    fclose(f);
    if (n != want) { free(b); return NULL; }
    return b;
}

struct test_depth_span { unsigned none, lo, hi; };

static inline struct test_depth_span test_depth11_span(const uint16_t *px, size_t n)
{
    struct test_depth_span s = { 0, 2047, 0 };
    for (size_t i = 0; i < n; i++) {
        if (px[i] == 2047) { s.none++; continue; }
        if (px[i] < s.lo) s.lo = px[i];
        if (px[i] > s.hi) s.hi = px[i];
    }
    return s;
}
#endif
