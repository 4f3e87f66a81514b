/* SPDX-License-Identifier: Apache-2.0 */
/* faces_fixture.h — the faces stage as the tests and benchmarks open it: the loop's settings
 * (tracking on, TRK_MAX_FACES faces, a 20,000-window detection budget, depth-gated, re-anchored
 * every 10 frames, ids kept 2,000 ms) with the detector and the build folder of the caller's
 * choosing, and an arena of exactly faces_arena_bytes on the heap (a test's, never the loop's).
 *
 *   struct faces_settings s; tfx_faces_settings(&s, FACES_DET_HAAR, "build");
 *   s.reid_ms = 500;                                  (a test changes what it studies)
 *   void *mem; struct avb_arena a; struct faces *f;
 *   int rc = tfx_faces_open(&s, 640, 480, "reid test", &a, &mem, &f);   (0 or -errno; free(mem))
 *
 * Errors: -ENOENT when the models are not in BUILD/models (faces_arena_bytes), -ENOMEM, or what
 * faces_open returns; *mem is NULL or the caller's to free. Header only (C and C++). */
#ifndef TESTS_FACES_FIXTURE_H
#define TESTS_FACES_FIXTURE_H
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/arena.h"
#include "faces/faces.h"

static inline void tfx_faces_settings(struct faces_settings *s, int detector, const char *build_dir)
{
    memset(s, 0, sizeof *s);
    s->enabled = true;
    s->max_faces = TRK_MAX_FACES;
    s->detect_budget = 20000;
    s->depth_gating = true;
    s->reanchor_frames = 10;
    s->reid_ms = 2000;
    s->detector = detector;
    snprintf(s->models, sizeof s->models, "%s/models", build_dir);
}

static inline int tfx_faces_open(const struct faces_settings *s, int w, int h, const char *arena_name,
                                 struct avb_arena *a, void **mem, struct faces **out)
{
    size_t bytes = 0;
    *mem = NULL;
    *out = NULL;
    if (faces_arena_bytes(s, w, h, &bytes)) return -ENOENT;
    if (!(*mem = malloc(bytes))) return -ENOMEM;
    avb_arena_init(a, arena_name, *mem, bytes);
    return faces_open(s, a, w, h, out);
}
#endif
