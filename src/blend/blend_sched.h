/* SPDX-License-Identifier: Apache-2.0 */
/* blend_sched.h — a scripted weight schedule: drives evaluation and preview until live AU weights exist.
 *
 * Text format, one statement per line, '#' starts a comment:
 *   fps 30                       frames per second of the output, 1..240 (default 30)
 *   faces 2                      number of faces 1..4 (default 1)
 *   duration 6.5                 seconds (default: the time of the last key)
 *   key 1.25 [face=N] NAME=W ... at 1.25 s, target NAME (a basis target name, e.g. AU12 or
 *                                jawOpen) of face N (default 0) has weight W in [-1, 1]
 * Every (face, target) channel starts at weight 0 at time 0, is linear between its keys and holds
 * its last value. Keys of one channel must come in increasing time. Errors are logged as
 * "FILE:LINE: what" and the parse returns -EINVAL.
 * Sampling is integer-only (times in ms, weights q15) and allocation-free, O(n_keys) per face. */
#ifndef AVB_BLEND_SCHED_H
#define AVB_BLEND_SCHED_H
#include <stdint.h>
#include "blend/blend_basis.h"

#define BLEND_SCHED_MAX_KEYS 4096

struct blend_key {
    int32_t t_ms;
    uint8_t face, target;
    int16_t w_q15;
};

struct blend_sched {
    int fps, n_faces;
    int32_t duration_ms;
    int n_keys;
    struct blend_key keys[BLEND_SCHED_MAX_KEYS];
};

/* The built-in demo (--demo): two faces, about 9 s of AU and ARKit expressions. */
extern const char blend_sched_demo[];

/* Parses text (NUL-terminated; what names it in errors) against basis b. */
int blend_sched_parse(struct blend_sched *s, const char *text, const char *what, const struct blend_basis *b);
/* Reads and parses a file (up to 1 MiB). */
int blend_sched_load(struct blend_sched *s, const char *path, const struct blend_basis *b);

static inline int blend_sched_frames(const struct blend_sched *s)
{
    return (int)((int64_t)s->duration_ms * s->fps / 1000) + 1;
}
/* Weights of face f at time t_ms into w_q15[n_targets] (all other targets 0). */
void blend_sched_sample(const struct blend_sched *s, int32_t t_ms, int f, int n_targets, int16_t *w_q15);
#endif
