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

/* The leaf sum's kernel: acc[e] += r0[e] * 2^d0 + r1[e] * 2^d1 + r2[e] * 2^d2 + r3[e] * 2^d3 for
 * e < n, in int32, exactly (integer adds: any order gives the same sum). Needs d <= 13 and
 * 4 * 2^15 * 2^d_max < 2^31 for the partial sums, both implied by the load check T * 2^15 * 2^d_max < 2^31
 * once T >= 4 (a cascade of fewer trees adds row by row). SSE2: two rows interleaved per pmaddwd
 * (int16 x int16 -> int32 pairs, the multiplier 2^d as int16); NEON: vmlal_n_s16 per row; else C.
 * Example: rows {3, -1}, {1, 1}, {0, 0}, {0, 0} with d = 2, 0, 0, 0 add {13, -3} to acc. */
#if defined(__SSE2__) && !defined(AVB_SIMD_OFF)
#include <emmintrin.h>
#define LM_ROWS4_NAME "sse2"
#elif defined(__ARM_NEON) && defined(__aarch64__) && !defined(AVB_SIMD_OFF)
#include <arm_neon.h>
#define LM_ROWS4_NAME "neon"
#else
#define LM_ROWS4_NAME "scalar"
#endif
static inline void lm_rows4_c(int32_t *acc, const int16_t *const r[4], const uint8_t d[4], int n, int e)
{
    const int32_t m0 = (int32_t)1 << d[0], m1 = (int32_t)1 << d[1], m2 = (int32_t)1 << d[2], m3 = (int32_t)1 << d[3];
    for (; e < n; e++)
        acc[e] += r[0][e] * m0 + r[1][e] * m1 + r[2][e] * m2 + r[3][e] * m3;
}
static inline void lm_rows4(int32_t *acc, const int16_t *const r[4], const uint8_t d[4], int n)
{
    int e = 0;
#if defined(__SSE2__) && !defined(AVB_SIMD_OFF)
    const __m128i m01 = _mm_set1_epi32((int32_t)((1u << d[0]) | (1u << d[1]) << 16));
    const __m128i m23 = _mm_set1_epi32((int32_t)((1u << d[2]) | (1u << d[3]) << 16));
    for (; e + 8 <= n; e += 8) {
        const __m128i a = _mm_loadu_si128((const __m128i *)(r[0] + e)), b = _mm_loadu_si128((const __m128i *)(r[1] + e));
        const __m128i c = _mm_loadu_si128((const __m128i *)(r[2] + e)), f = _mm_loadu_si128((const __m128i *)(r[3] + e));
        const __m128i lo = _mm_add_epi32(_mm_madd_epi16(_mm_unpacklo_epi16(a, b), m01),
                                         _mm_madd_epi16(_mm_unpacklo_epi16(c, f), m23));
        const __m128i hi = _mm_add_epi32(_mm_madd_epi16(_mm_unpackhi_epi16(a, b), m01),
                                         _mm_madd_epi16(_mm_unpackhi_epi16(c, f), m23));
        _mm_storeu_si128((__m128i *)(acc + e), _mm_add_epi32(_mm_loadu_si128((const __m128i *)(acc + e)), lo));
        _mm_storeu_si128((__m128i *)(acc + e + 4), _mm_add_epi32(_mm_loadu_si128((const __m128i *)(acc + e + 4)), hi));
    }
#elif defined(__ARM_NEON) && defined(__aarch64__) && !defined(AVB_SIMD_OFF)
    const int16_t m0 = (int16_t)(1 << d[0]), m1 = (int16_t)(1 << d[1]), m2 = (int16_t)(1 << d[2]), m3 = (int16_t)(1 << d[3]);
    for (; e + 8 <= n; e += 8) {
        int32x4_t lo = vld1q_s32(acc + e), hi = vld1q_s32(acc + e + 4);
        const int16x8_t a = vld1q_s16(r[0] + e), b = vld1q_s16(r[1] + e), c = vld1q_s16(r[2] + e), f = vld1q_s16(r[3] + e);
        lo = vmlal_n_s16(vmlal_n_s16(vmlal_n_s16(vmlal_n_s16(lo, vget_low_s16(a), m0), vget_low_s16(b), m1), vget_low_s16(c), m2), vget_low_s16(f), m3);
        hi = vmlal_n_s16(vmlal_n_s16(vmlal_n_s16(vmlal_n_s16(hi, vget_high_s16(a), m0), vget_high_s16(b), m1), vget_high_s16(c), m2), vget_high_s16(f), m3);
        vst1q_s32(acc + e, lo);
        vst1q_s32(acc + e + 4, hi);
    }
#endif
    lm_rows4_c(acc, r, d, n, e);
}

/* The two fit paths behind lm_fit_fixed / lm_fit_float (lm_model.c), which check the arguments
 * once for both (NULL pointers, image view, box; the float section for the float path). */
void lm_fixed_shape(const struct lm_model *m, const struct avb_grey *g, const struct lm_box *box, struct lm_shape *out);
void lm_float_shape(const struct lm_model *m, const struct avb_grey *g, const struct lm_box *box, struct lm_shape *out);
#endif
