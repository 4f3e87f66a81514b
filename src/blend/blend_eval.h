/* SPDX-License-Identifier: Apache-2.0 */
/* blend_eval.h — v = v0 + sum_i w_i dv_i in fixed point, for up to BLEND_MAX_FACES tracked faces.
 *
 * Inputs per face: one q15 weight per basis target (int16, 32767 = 1.0; negative weights allowed,
 * -32768 = -1.0), indexed like the basis (find indices with blend_basis_find/_find_au). The AU
 * engine fills these; until it exists a blend_sched schedule does.
 * Output per face: int32 positions in mm_q10 (see blend_basis.h), n_vertices * 3.
 * Arithmetic, per coordinate: acc (mm_q15, int32) = v0_mm_q10 << 5; for each target with w != 0:
 *   acc += (w_q15 * dv_mm_q10 + 512) >> 10;   then out = (acc + 16) >> 5.
 *   Worked example: dv = 2048 (2.0 mm), w = 16384 (0.5): 16384 * 2048 = 33554432 (mm_q25),
 *   + 512 >> 10 = 32768 (mm_q15 = 1.0 mm); with v0 = 10240 (10 mm) the output is 11264 (11.0 mm).
 *   Range: |w * dv| <= 2^30, each term <= 2^20 after the shift, 64 terms + |v0| (<= 2^22) stay
 *   below 2^31. Error against double with the same int16 deltas: < 0.5 LSB per term in mm_q15
 *   plus 0.5 LSB of mm_q10 at the end, i.e. < 0.0005 mm + 64 * 0.000015 mm.
 * Real-time contract: blend_eval_init carves everything from the arena; blend_eval_faces touches
 * only that memory (no allocation, no stdio), bounded by n_faces * n_targets * n_vertices * 3. */
#ifndef AVB_BLEND_EVAL_H
#define AVB_BLEND_EVAL_H
#include <stdint.h>
#include "blend/blend_basis.h"
#include "core/arena.h"

#define BLEND_MAX_FACES 4

struct blend_eval {
    const struct blend_basis *basis;
    int max_faces;
    int16_t *w_q15;        /* max_faces * n_targets: the weights of the current frame */
    int32_t *v_mm_q10;     /* max_faces * n_vertices * 3: the evaluated meshes */
    int32_t *acc_mm_q15;   /* n_vertices * 3 scratch */
};

/* max_faces 1..BLEND_MAX_FACES. Returns 0, -EINVAL or -ENOMEM. */
int blend_eval_init(struct blend_eval *e, struct avb_arena *a, const struct blend_basis *b, int max_faces);

/* Weights of face f (row of n_targets q15 values); a helper for callers that fill them in place. */
static inline int16_t *blend_eval_weights(struct blend_eval *e, int f)
{
    return e->w_q15 + (long)f * e->basis->n_targets;
}
static inline const int32_t *blend_eval_mesh(const struct blend_eval *e, int f)
{
    return e->v_mm_q10 + (long)f * e->basis->n_vertices * 3;
}

/* Evaluates faces 0..n_faces-1 from their weight rows into their meshes. Returns 0 or -EINVAL. */
int blend_eval_faces(struct blend_eval *e, int n_faces);

/* One face, explicit buffers (the core of blend_eval_faces): w_q15[n_targets] -> out[n_vertices*3].
 * scratch holds n_vertices * 3 int32. */
void blend_eval_one(const struct blend_basis *b, const int16_t *w_q15, int32_t *out_mm_q10, int32_t *scratch);

/* The double reference: same int16 deltas, real arithmetic; out in mm. Used by tests and tools. */
void blend_eval_ref(const struct blend_basis *b, const double *w, double *out_mm);

/* Binds a producer's output order to basis rows, once at init, so the AU engine (or any source of
 * ARKit-named weights) plugs in without name lookups per frame: input k -> row[k] (-1: the basis
 * has no such target, the input is ignored; logged at debug level, the caller reports the count). */
struct blend_map {
    int n;
    int8_t row[BLEND_MAX_TARGETS];
};
/* names[k] = basis target name of input k (e.g. "mouthSmileLeft", "AU12"). Returns the number
 * mapped; a name the basis lacks maps to -1 (its weight is ignored) and is logged at debug level. */
int blend_map_names(struct blend_map *m, const struct blend_basis *b, const char *const *names, int n);
/* Writes face f's weight row: all targets 0, then w_q15[k] into row[k]. Loop code. */
void blend_eval_set(struct blend_eval *e, int f, const struct blend_map *m, const int16_t *w_q15);

/* Converts a weight in [-1, 1] (clamped) to q15 with rounding: 0.5 -> 16384, 1.0 -> 32767. */
int16_t blend_q15_from_double(double w);
#endif
