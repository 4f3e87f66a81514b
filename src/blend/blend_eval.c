/* SPDX-License-Identifier: Apache-2.0 */
/* blend_eval.c — fixed-point blendshape evaluation (contract in blend_eval.h). Loop code. */
#include "blend/blend_eval.h"
#include <errno.h>
#include <math.h>
#include <string.h>
#include "core/log.h"

int blend_eval_init(struct blend_eval *e, struct avb_arena *a, const struct blend_basis *b, int max_faces)
{
    if (!b || b->n_vertices <= 0 || b->n_targets <= 0 || max_faces < 1 || max_faces > BLEND_MAX_FACES) {
        LOG_E("blend", "eval init: max_faces %d (1..%d) or empty basis", max_faces, BLEND_MAX_FACES);
        return -EINVAL;
    }
    e->basis = b;
    e->max_faces = max_faces;
    e->w_q15 = AVB_ARENA_NEW(a, int16_t, max_faces * b->n_targets, "blend weights");
    e->v_mm_q10 = AVB_ARENA_NEW(a, int32_t, max_faces * b->n_vertices * 3, "blend meshes");
    e->acc_mm_q15 = AVB_ARENA_NEW(a, int32_t, b->n_vertices * 3, "blend scratch");
    if (!e->w_q15 || !e->v_mm_q10 || !e->acc_mm_q15) return -ENOMEM;
    return 0;
}

void blend_eval_one(const struct blend_basis *b, const int16_t *w_q15, int32_t *out, int32_t *acc)
{
    const int n = b->n_vertices * 3;
    const int32_t *v0 = b->neutral_mm_q10;
    for (int k = 0; k < n; k++)
        acc[k] = v0[k] * 32;                       /* mm_q10 -> mm_q15 */
    for (int t = 0; t < b->n_targets; t++) {
        const int32_t w = w_q15[t];
        if (!w) continue;                          /* most weights are 0 in a real frame */
        const int16_t *dv = b->dv_mm_q10 + (long)t * n;
        for (int k = 0; k < n; k++)
            acc[k] += (w * dv[k] + 512) >> 10;     /* mm_q25 -> mm_q15, rounded */
    }
    for (int k = 0; k < n; k++)
        out[k] = (acc[k] + 16) >> 5;               /* mm_q15 -> mm_q10, rounded */
}

int blend_eval_faces(struct blend_eval *e, int n_faces)
{
    if (n_faces < 0 || n_faces > e->max_faces) {
        LOG_E("blend", "eval: %d faces, initialised for at most %d", n_faces, e->max_faces);
        return -EINVAL;
    }
    for (int f = 0; f < n_faces; f++)
        blend_eval_one(e->basis, blend_eval_weights(e, f), e->v_mm_q10 + (long)f * e->basis->n_vertices * 3,
                       e->acc_mm_q15);
    return 0;
}

void blend_eval_ref(const struct blend_basis *b, const double *w, double *out)
{
    const int n = b->n_vertices * 3;
    for (int k = 0; k < n; k++)
        out[k] = b->neutral_mm_q10[k] / 1024.0;
    for (int t = 0; t < b->n_targets; t++) {
        if (w[t] == 0.0) continue;
        const int16_t *dv = b->dv_mm_q10 + (long)t * n;
        for (int k = 0; k < n; k++)
            out[k] += w[t] * (dv[k] / 1024.0);
    }
}

int16_t blend_q15_from_double(double w)
{
    if (w != w) return 0;                          /* NaN */
    if (w <= -1.0) return -32768;
    double q = floor(w * 32768.0 + 0.5);
    return (int16_t)(q > 32767.0 ? 32767 : q);
}

int blend_map_names(struct blend_map *m, const struct blend_basis *b, const char *const *names, int n)
{
    int got = 0;
    m->n = n > BLEND_MAX_TARGETS ? BLEND_MAX_TARGETS : n;
    for (int k = 0; k < m->n; k++) {
        int r = blend_basis_find(b, names[k]);
        m->row[k] = (int8_t)(r >= 0 ? r : -1);
        if (r < 0) LOG_D("blend", "'%s' (input %d) has no target in the basis; its weight is ignored", names[k], k);
        else got++;
    }
    return got;
}

void blend_eval_set(struct blend_eval *e, int f, const struct blend_map *m, const int16_t *w_q15)
{
    int16_t *row = blend_eval_weights(e, f);
    memset(row, 0, sizeof(int16_t) * (size_t)e->basis->n_targets);
    for (int k = 0; k < m->n; k++)
        if (m->row[k] >= 0) row[m->row[k]] = w_q15[k];
}
