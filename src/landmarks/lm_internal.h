/* SPDX-License-Identifier: Apache-2.0 */
/* lm_internal.h — the loaded model as the fit functions see it (pointers into the blob, which lives
 * in arena memory) plus values derived once at load. Internal to src/landmarks. */
#ifndef AVB_LM_INTERNAL_H
#define AVB_LM_INTERNAL_H
#include "landmarks/landmarks.h"
#include "landmarks/lm_blob.h"

struct lm_model {
    int points, cascades, trees, depth, pool, nodes, leaves;
    uint32_t crc32;
    size_t bytes;
    const int32_t *mean_q24;          /* [2P] */
    const uint8_t *anchor;            /* [C][K] */
    const int32_t *delta_q24;         /* [C][K][2] */
    const uint8_t *acc_shift;         /* [C] */
    const uint32_t *tree;             /* [C][T][L] TREE words: nodes and leaf shifts (lm_blob.h) */
    const int16_t *leaf_q;            /* [C][T][L][2P] */
    const float *mean_f, *delta_f, *leaf_f;   /* NULL in the compact blob */
    /* Derived at load for the integer similarity: the mean shape centred on its centroid (Q24) and
     * d_q24 = sum(x^2 + y^2) of it, in Q24 (so a_q24 = sum(from_q24 * cur_q24) / d_q24). */
    int32_t from_c_q24[2 * LM_POINTS];
    int64_t d_q24;
    /* Same for the float path, in double as dlib computes it (centred mean, sum of squares). */
    double from_c[2 * LM_POINTS];
    double from_ss;
};

/* The two fit paths behind lm_fit_fixed / lm_fit_float (lm_model.c), which check the arguments
 * once for both (NULL pointers, image view, box; the float section for the float path). */
void lm_fixed_shape(const struct lm_model *m, const struct avb_grey *g, const struct lm_box *box, struct lm_shape *out);
void lm_float_shape(const struct lm_model *m, const struct avb_grey *g, const struct lm_box *box, struct lm_shape *out);
#endif
