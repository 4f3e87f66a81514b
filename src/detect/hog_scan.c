/* SPDX-License-Identifier: Apache-2.0 */
/* hog_scan.c — init, the pyramid sweep, filter scans (float: dlib's separable filtering; fixed:
 * int16 dot products), mapping of hits to image rectangles and non-maximum suppression.
 *
 * Facts from dlib 19.24 (scan_fhog_pyramid.h, spatial_filtering.h, object_detector.h,
 * image_pyramid.h, fhog.h, box_overlap_testing.h; read, not copied):
 *  - levels: the image rectangle is shrunk with pyramid_down<N>::rect_down ((p - 0.3) (N-1)/N,
 *    rounded) until it is below the minimum layer size; each layer is resized to
 *    (N-1) size / N (integer division) from the previous one.
 *  - float_spatially_filter_image_separable: a row pass over every row, then a column pass, both
 *    over [len/2, size - (len-1)/2); columns in blocks of 8 while c < last - 7 sum their taps in
 *    three accumulators (taps 0,3,6,.. / 1,4,7,.. / 2,5,8,..; then a + (b + c)), the other
 *    columns in tap order; every rank-1 term of every plane adds onto the saliency image.
 *  - a hit: saliency >= threshold + adjust; its rectangle: the filter-sized rectangle centred on
 *    the hit (centered_rect), fhog_to_image ((p + 1 - (len-1)/2) cell + 1 +- cell/2), then
 *    rect_up per level (p (N/(N-1)) + 0.3), rounded (floor(v + 0.5)).
 *  - confidence = score - threshold; all filters' hits sorted by confidence (descending), then
 *    greedily kept unless they overlap a kept box: intersection / bounding-box area > iou_thresh
 *    or intersection / either area > covered_thresh (inclusive integer rectangles). */
#pragma GCC optimize("tree-vectorize")
#include "detect/hog_internal.h"
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/fixed.h"
#include "core/log.h"
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#define MOD "hog"

void hog_params_default(struct hog_params *p)
{
    p->path = HOG_FIXED;
    p->upsample = 0;
    p->adjust = 0;
}

static void up_size(int w, int h, int *uw, int *uh)
{
    /* pyramid_down<2>::rect_up of (0, 0, w-1, h-1): ((p + (1.25, 0.75)) * 2), rounded. */
    *uw = (int)floor(((double)(w - 1) + 1.25) * 2 + 0.5) + 1;
    *uh = (int)floor(((double)(h - 1) + 0.75) * 2 + 0.5) + 1;
}

struct hog_sizes { size_t img, cells_h, norm, plane; };

static void sizes_for(const struct hog_model *m, int max_w, int max_h, int max_up, struct hog_sizes *s)
{
    int w = max_w, h = max_h;
    if (max_up) up_size(max_w, max_h, &w, &h);
    struct hog_map map;
    hog_map_size(m, w, h, &map);
    const size_t cnr = (size_t)map.hog_nr + 2, cnc = (size_t)map.hog_nc + 2;
    s->img = (size_t)w * (size_t)h;
    s->cells_h = (cnr + 2) * (cnc + 2) * 18;
    s->norm = cnr * cnc;
    s->plane = (size_t)(map.ph ? map.ph : 1) * (size_t)(map.pw ? map.pw : 1);
}

size_t hog_arena_bytes(const struct hog_model *m, int max_w, int max_h, int max_upsample)
{
    struct hog_sizes s;
    sizes_for(m, max_w, max_h, max_upsample, &s);
    size_t b = sizeof(struct hog) + 64 * 16;
    b += (max_upsample ? s.img : 0) + 2 * s.img;
    b += s.cells_h * 8 + s.norm * 28 + 2 * 64 + HOG_BIN_TABLE + 64;
    b += s.plane * 4 * (HOG_PLANES + 2) + s.plane * 2 * HOG_PLANES_PAD;
    b += ((size_t)(max_upsample ? 2 * max_w + 2 : max_w) + 8) * 9 + 3 * 64;
    b += 12 * ((size_t)(max_upsample ? 2 * max_w + 2 : max_w) / 8 + HOG_MAX_FILT + 8) + 2 * (HOG_LEN_MAX + 1) + 128;
    b += sizeof(struct hog_cand) * HOG_MAX_CANDIDATES + sizeof(struct hog_box) * HOG_MAX_KEPT;
    return b;
}

int hog_init(const struct hog_model *m, struct avb_arena *a, int max_w, int max_h,
                 int max_upsample, struct hog **out)
{
    *out = NULL;
    if (!m || max_w < 1 || max_h < 1 || max_w > 8192 || max_h > 8192 || max_upsample < 0 || max_upsample > 1) {
        LOG_E(MOD, "init: bad limits %dx%d, upsample %d (1..8192 px, upsample 0/1)", max_w, max_h, max_upsample);
        return -EINVAL;
    }
    struct hog_sizes s;
    sizes_for(m, max_w, max_h, max_upsample, &s);
    struct hog *d = AVB_ARENA_NEW(a, struct hog, 1, "hog");
    if (!d) return -ENOMEM;
    d->m = m;
    d->max_w = max_w;
    d->max_h = max_h;
    d->max_up = max_upsample;
    d->img_bytes = s.img;
    d->plane_floats = s.plane;
    d->up = max_upsample ? avb_arena_alloc(a, s.img, 64, "hog upsampled") : NULL;
    d->lay[0] = avb_arena_alloc(a, s.img, 64, "hog layer");
    d->lay[1] = avb_arena_alloc(a, s.img, 64, "hog layer");
    d->hist = avb_arena_alloc(a, s.cells_h * 4, 64, "hog hist");
    d->norm = avb_arena_alloc(a, s.norm * 4, 64, "hog norm");
    d->feat = avb_arena_alloc(a, s.plane * 4 * HOG_PLANES, 64, "hog planes");
    d->scratch = avb_arena_alloc(a, s.plane * 4, 64, "hog scratch");
    d->sal = avb_arena_alloc(a, s.plane * 4, 64, "hog saliency");
    d->acc = AVB_ARENA_NEW(a, float, 3 * ((size_t)(max_upsample ? 2 * max_w + 2 : max_w) / 8 + HOG_MAX_FILT + 8), "hog accumulators");
    d->sqrt_q6 = AVB_ARENA_NEW(a, uint16_t, HOG_LEN_MAX + 1, "hog sqrt table");
    d->bin_q = avb_arena_alloc(a, HOG_BIN_TABLE, 64, "hog bin table");
    d->hist_q = avb_arena_alloc(a, s.cells_h * 4, 64, "hog hist q");
    d->norm_q = avb_arena_alloc(a, s.norm * 8, 64, "hog norm q");
    d->blk_nn = AVB_ARENA_NEW(a, int64_t, s.norm, "hog block norms");
    d->blk_k = AVB_ARENA_NEW(a, uint64_t, s.norm, "hog block scales");
    d->feat_q = avb_arena_alloc(a, s.plane * 2 * HOG_PLANES_PAD, 64, "hog cells q");
    const size_t maxcols = (size_t)(max_upsample ? 2 * max_w + 2 : max_w) + 8;
    d->xl = AVB_ARENA_NEW(a, int32_t, maxcols, "hog resize cols");
    d->xw = AVB_ARENA_NEW(a, uint32_t, maxcols, "hog resize weights");
    d->xr = AVB_ARENA_NEW(a, uint8_t, maxcols, "hog resize rounding");
    d->cand = AVB_ARENA_NEW(a, struct hog_cand, HOG_MAX_CANDIDATES, "hog candidates");
    d->kept = AVB_ARENA_NEW(a, struct hog_box, HOG_MAX_KEPT, "hog kept");
    if ((max_upsample && !d->up) || !d->lay[0] || !d->lay[1] || !d->hist || !d->norm || !d->feat || !d->scratch ||
        !d->sal || !d->acc || !d->sqrt_q6 || !d->bin_q || !d->hist_q || !d->norm_q || !d->blk_nn || !d->blk_k || !d->feat_q || !d->xl || !d->xw || !d->xr || !d->cand || !d->kept)
        return -ENOMEM;
    for (uint32_t k = 0; k <= HOG_LEN_MAX; k++) d->sqrt_q6[k] = avb_isqrt32(k << 12);
    hog_bin_table(d->bin_q);
    *out = d;
    return 0;
}

static void add_cand(struct hog *d, int filter, int level, int r, int c, float score, double conf)
{
    if (d->n_cand >= HOG_MAX_CANDIDATES) {
        d->n_dropped++;
        return;
    }
    d->cand[d->n_cand++] = (struct hog_cand){ .conf = conf, .score = score, .filter = filter, .level = level, .r = r, .c = c };
}

/* One rank-1 term: out (+)= col (x) row correlated with in, dlib's summation order per element
 * (three accumulators t0, t1, t2 over taps 0,3,6.. / 1,4,7.. / 2,5,8.., then t0 + (t1 + t2), in
 * the columns of its 8-wide blocks; taps in order in the others), computed a row at a time so the
 * column loops vectorise without changing any element's order of operations. acc: 3 x pw floats. */
static void sep_term(const float *in, int ph, int pw, const float *rowf, int nk, const float *colf, int nm,
                     float *scratch, float *out, int add_to, float *acc)
{
    const int first_row = nm / 2, first_col = nk / 2;
    const int last_row = ph - (nm - 1) / 2, last_col = pw - (nk - 1) / 2;
    int blk_end = first_col;
    while (blk_end < last_col - 7) blk_end += 8;
    float *a0 = acc, *a1 = acc + pw, *a2 = acc + 2 * (size_t)pw;
    for (int r = 0; r < ph; r++) {
        const float *src = in + (size_t)r * (size_t)pw - first_col;
        float *dst = scratch + (size_t)r * (size_t)pw;
        for (int c = first_col; c < last_col; c++) a0[c] = a1[c] = a2[c] = 0;
        int n = 0;
        for (; n < nk - 2; n += 3) {
            const float f0 = rowf[n], f1 = rowf[n + 1], f2 = rowf[n + 2];
            for (int c = first_col; c < blk_end; c++) {
                a0[c] += src[c + n] * f0;
                a1[c] += src[c + n + 1] * f1;
                a2[c] += src[c + n + 2] * f2;
            }
        }
        for (; n < nk; n++)
            for (int c = first_col; c < blk_end; c++) a0[c] += src[c + n] * rowf[n];
        for (int c = first_col; c < blk_end; c++) dst[c] = a0[c] + (a1[c] + a2[c]);
        for (int c = blk_end; c < last_col; c++) {
            float t = 0;
            for (int k = 0; k < nk; k++) t += src[c + k] * rowf[k];
            dst[c] = t;
        }
    }
    for (int r = first_row; r < last_row; r++) {
        const float *src = scratch + (size_t)(r - first_row) * (size_t)pw;
        float *dst = out + (size_t)r * (size_t)pw;
        for (int c = first_col; c < last_col; c++) a0[c] = a1[c] = a2[c] = 0;
        int n = 0;
        for (; n < nm - 2; n += 3) {
            const float f0 = colf[n], f1 = colf[n + 1], f2 = colf[n + 2];
            const float *s0 = src + (size_t)n * (size_t)pw, *s1 = s0 + pw, *s2 = s1 + pw;
            for (int c = first_col; c < blk_end; c++) {
                a0[c] += s0[c] * f0;
                a1[c] += s1[c] * f1;
                a2[c] += s2[c] * f2;
            }
        }
        for (; n < nm; n++) {
            const float *s0 = src + (size_t)n * (size_t)pw;
            for (int c = first_col; c < blk_end; c++) a0[c] += s0[c] * colf[n];
        }
        if (add_to)
            for (int c = first_col; c < blk_end; c++) dst[c] = (a0[c] + (a1[c] + a2[c])) + dst[c];
        else
            for (int c = first_col; c < blk_end; c++) dst[c] = a0[c] + (a1[c] + a2[c]);
        for (int c = blk_end; c < last_col; c++) {
            float t = 0;
            for (int k = 0; k < nm; k++) t += src[(size_t)k * (size_t)pw + (size_t)c] * colf[k];
            if (add_to) dst[c] += t;
            else dst[c] = t;
        }
    }
}

void hog_scan_float(struct hog *d, const struct hog_map *map, int level, double adjust, uint32_t *positions)
{
    const struct hog_model *m = d->m;
    if (!map->ph) return;
    const int first_row = m->rows / 2, first_col = m->cols / 2;
    const int last_row = map->ph - (m->rows - 1) / 2, last_col = map->pw - (m->cols - 1) / 2;
    for (int i = 0; i < m->n_filters; i++) {
        const struct hog_filter *f = &m->f[i];
        if (!f->n_terms) continue; /* dlib: an empty area, no hits */
        for (int j = 0; j < f->n_terms; j++) {
            const struct hog_term *t = &f->terms[j];
            sep_term(d->feat + (size_t)t->plane * d->plane_floats, map->ph, map->pw, t->row, m->cols, t->col, m->rows,
                     d->scratch, d->sal, j > 0, d->acc);
        }
        const double thr = f->thresh + adjust;
        for (int r = first_row; r < last_row; r++)
            for (int c = first_col; c < last_col; c++) {
                const float v = d->sal[(size_t)r * (size_t)map->pw + (size_t)c];
                if ((double)v >= thr) add_cand(d, i, level, r, c, v, (double)v - f->thresh);
            }
        *positions += (uint32_t)((last_row - first_row) * (last_col - first_col));
    }
}

/* One window's score: rows x (cols x 32) int16 features times the same number of int16 weights,
 * each filter row one contiguous run of cols x 32 values (the feature rows rstride apart). One
 * accumulation per window, reduced once: with SSE2 pmaddwd (8 products per instruction, two
 * accumulators); elsewhere a plain loop per row the compiler vectorises. Exact integer sums either
 * way: no partial sum exceeds the bound on the whole (sum of |w| |f| < 2^31, hog.h), so every path
 * gives the same int32. */
static inline __attribute__((always_inline)) int32_t dot_window(const int16_t *win, size_t rstride, const int16_t *w, int rows, int cols)
{
    const int n = cols * HOG_PLANES_PAD;
#if defined(__SSE2__)
    __m128i acc0 = _mm_setzero_si128(), acc1 = _mm_setzero_si128();
    for (int y = 0; y < rows; y++) {
        const int16_t *a = win + (size_t)y * rstride, *b = w + (size_t)y * (size_t)n;
        for (int k = 0; k < n; k += 16) {
            acc0 = _mm_add_epi32(acc0, _mm_madd_epi16(_mm_loadu_si128((const __m128i *)(const void *)(a + k)),
                                                      _mm_loadu_si128((const __m128i *)(const void *)(b + k))));
            acc1 = _mm_add_epi32(acc1, _mm_madd_epi16(_mm_loadu_si128((const __m128i *)(const void *)(a + k + 8)),
                                                      _mm_loadu_si128((const __m128i *)(const void *)(b + k + 8))));
        }
    }
    acc0 = _mm_add_epi32(acc0, acc1);
    acc0 = _mm_add_epi32(acc0, _mm_shuffle_epi32(acc0, 0x4e));
    acc0 = _mm_add_epi32(acc0, _mm_shuffle_epi32(acc0, 0xb1));
    return _mm_cvtsi128_si32(acc0);
#else
    int32_t s = 0;
    for (int y = 0; y < rows; y++) {
        const int16_t *a = win + (size_t)y * rstride, *b = w + (size_t)y * (size_t)n;
        for (int k = 0; k < n; k++) s += (int32_t)a[k] * (int32_t)b[k];
    }
    return s;
#endif
}

#if defined(__SSE2__)
static inline __m128i madd(const int16_t *a, const int16_t *b)
{
    return _mm_madd_epi16(_mm_loadu_si128((const __m128i *)(const void *)a), _mm_loadu_si128((const __m128i *)(const void *)b));
}
static inline int32_t hsum(__m128i v)
{
    v = _mm_add_epi32(v, _mm_shuffle_epi32(v, 0x4e));
    v = _mm_add_epi32(v, _mm_shuffle_epi32(v, 0xb1));
    return _mm_cvtsi128_si32(v);
}

/* Five filters' scores of one window in one pass: each feature vector is loaded once for all
 * five (dlib's model has five filters); the same exact integer sums as dot_window. */
static void dot_window5(const int16_t *win, size_t rstride, const int16_t *const w[5], int rows, int cols, int32_t out[5])
{
    const int n = cols * HOG_PLANES_PAD;
    __m128i a0 = _mm_setzero_si128(), a1 = a0, a2 = a0, a3 = a0, a4 = a0;
    for (int y = 0; y < rows; y++) {
        const int16_t *a = win + (size_t)y * rstride;
        const size_t o = (size_t)y * (size_t)n;
        const int16_t *w0 = w[0] + o, *w1 = w[1] + o, *w2 = w[2] + o, *w3 = w[3] + o, *w4 = w[4] + o;
        for (int k = 0; k < n; k += 8) {
            const __m128i f = _mm_loadu_si128((const __m128i *)(const void *)(a + k));
            a0 = _mm_add_epi32(a0, _mm_madd_epi16(f, _mm_loadu_si128((const __m128i *)(const void *)(w0 + k))));
            a1 = _mm_add_epi32(a1, _mm_madd_epi16(f, _mm_loadu_si128((const __m128i *)(const void *)(w1 + k))));
            a2 = _mm_add_epi32(a2, _mm_madd_epi16(f, _mm_loadu_si128((const __m128i *)(const void *)(w2 + k))));
            a3 = _mm_add_epi32(a3, _mm_madd_epi16(f, _mm_loadu_si128((const __m128i *)(const void *)(w3 + k))));
            a4 = _mm_add_epi32(a4, _mm_madd_epi16(f, _mm_loadu_si128((const __m128i *)(const void *)(w4 + k))));
        }
    }
    out[0] = hsum(a0);
    out[1] = hsum(a1);
    out[2] = hsum(a2);
    out[3] = hsum(a3);
    out[4] = hsum(a4);
}
#endif

void hog_scan_fixed(struct hog *d, const struct hog_map *map, int level, double adjust, uint32_t *positions)
{
    const struct hog_model *m = d->m;
    if (!map->ph) return;
    const int first_row = m->rows / 2, first_col = m->cols / 2;
    const int last_row = map->ph - (m->rows - 1) / 2, last_col = map->pw - (m->cols - 1) / 2;
    const double scale = ldexp(1.0, HOG_FEAT_FRAC + m->w_frac);
    const size_t rstride = (size_t)map->pw * HOG_PLANES_PAD;
#if defined(__SSE2__)
    if (m->n_filters == 5) { /* dlib's model: the five filters together, window by window */
        const int16_t *w[5];
        int32_t thr_q[5];
        for (int i = 0; i < 5; i++) {
            const struct hog_filter *f = &m->f[i];
            const double thr_d = ceil((f->thresh + adjust) * scale);
            w[i] = f->w_q;
            thr_q[i] = !f->n_terms ? INT32_MAX /* dlib: an empty filter has no hits */
                       : thr_d > 2147483647.0 ? INT32_MAX : thr_d < -2147483647.0 ? -INT32_MAX : (int32_t)thr_d;
            if (f->n_terms) *positions += (uint32_t)((last_row - first_row) * (last_col - first_col));
        }
        for (int r = first_row; r < last_row; r++)
            for (int c = first_col; c < last_col; c++) {
                const int16_t *win = d->feat_q + (size_t)(r - first_row) * rstride + (size_t)(c - first_col) * HOG_PLANES_PAD;
                int32_t sc[5];
                dot_window5(win, rstride, w, m->rows, m->cols, sc);
                for (int i = 0; i < 5; i++)
                    if (m->f[i].n_terms && sc[i] >= thr_q[i])
                        add_cand(d, i, level, r, c, (float)(sc[i] / scale), sc[i] / scale - m->f[i].thresh);
            }
        return;
    }
#endif
    for (int i = 0; i < m->n_filters; i++) {
        const struct hog_filter *f = &m->f[i];
        if (!f->n_terms) continue;
        const double thr_d = ceil((f->thresh + adjust) * scale);
        const int32_t thr_q = thr_d > 2147483647.0 ? INT32_MAX : thr_d < -2147483647.0 ? -INT32_MAX : (int32_t)thr_d;
        for (int r = first_row; r < last_row; r++)
            for (int c = first_col; c < last_col; c++) {
                const int16_t *win = d->feat_q + (size_t)(r - first_row) * rstride + (size_t)(c - first_col) * HOG_PLANES_PAD;
                /* dlib's model: 10 x 10 cells, a constant trip count the compiler unrolls */
                const int32_t s = m->rows == 10 && m->cols == 10 ? dot_window(win, rstride, f->w_q, 10, 10)
                                                                  : dot_window(win, rstride, f->w_q, m->rows, m->cols);
                if (s >= thr_q) add_cand(d, i, level, r, c, (float)(s / scale), s / scale - f->thresh);
            }
        *positions += (uint32_t)((last_row - first_row) * (last_col - first_col));
    }
}

static int cand_cmp(const void *pa, const void *pb)
{
    const struct hog_cand *a = pa, *b = pb;
    if (a->conf != b->conf) return a->conf > b->conf ? -1 : 1;
    if (a->filter != b->filter) return a->filter - b->filter;
    if (a->level != b->level) return a->level - b->level;
    if (a->r != b->r) return a->r - b->r;
    return a->c - b->c;
}

static long fhog_to_image_1(long p, int len, int cell)
{
    long v = (p + 1 - (len - 1) / 2) * cell + 1;
    return v + (v >= 0 ? cell / 2 : -(cell / 2));
}

static long round_half_up(double v) { return (long)floor(v + 0.5); }

static void cand_rect(const struct hog_model *m, const struct hog_cand *k, int upsample, struct hog_box *b)
{
    const long dw = m->cols - 2 * m->padding, dh = m->rows - 2 * m->padding;
    const long l = k->c - dw / 2, t = k->r - dh / 2, r = l + dw - 1, bt = t + dh - 1;
    double x0 = (double)fhog_to_image_1(l, m->cols, m->cell), y0 = (double)fhog_to_image_1(t, m->rows, m->cell);
    double x1 = (double)fhog_to_image_1(r, m->cols, m->cell), y1 = (double)fhog_to_image_1(bt, m->rows, m->cell);
    const double ratio = m->pyr_n / (m->pyr_n - 1.0);
    for (int i = 0; i < k->level; i++) {
        x0 = x0 * ratio + 0.3;
        y0 = y0 * ratio + 0.3;
        x1 = x1 * ratio + 0.3;
        y1 = y1 * ratio + 0.3;
    }
    long L = round_half_up(x0), T = round_half_up(y0), R = round_half_up(x1), B = round_half_up(y1);
    if (upsample) { /* pyramid_down<2>::rect_down: p / 2 - (1.25, 0.75) */
        L = round_half_up((double)L / 2.0 - 1.25);
        R = round_half_up((double)R / 2.0 - 1.25);
        T = round_half_up((double)T / 2.0 - 0.75);
        B = round_half_up((double)B / 2.0 - 0.75);
    }
    b->left = (int32_t)L;
    b->top = (int32_t)T;
    b->right = (int32_t)R;
    b->bottom = (int32_t)B;
    b->confidence = k->conf;
    b->filter = k->filter;
    b->level = k->level;
}

static double rect_area(long l, long t, long r, long b) { return (r < l || b < t) ? 0.0 : (double)(r - l + 1) * (double)(b - t + 1); }

static int overlaps(const struct hog_model *m, const struct hog_box *a, const struct hog_box *b)
{
    const long il = a->left > b->left ? a->left : b->left, ir = a->right < b->right ? a->right : b->right;
    const long it = a->top > b->top ? a->top : b->top, ib = a->bottom < b->bottom ? a->bottom : b->bottom;
    const double inner = rect_area(il, it, ir, ib);
    if (inner == 0) return 0;
    const long ul = a->left < b->left ? a->left : b->left, ur = a->right > b->right ? a->right : b->right;
    const long ut = a->top < b->top ? a->top : b->top, ub = a->bottom > b->bottom ? a->bottom : b->bottom;
    const double outer = rect_area(ul, ut, ur, ub);
    return inner / outer > m->iou_thresh || inner / rect_area(a->left, a->top, a->right, a->bottom) > m->cov_thresh ||
           inner / rect_area(b->left, b->top, b->right, b->bottom) > m->cov_thresh;
}

int hog_detect(struct hog *d, const struct avb_grey *img, const struct hog_params *p,
                   struct hog_box *out, int max_out, struct hog_stats *stats)
{
    struct hog_stats st = { 0, 0, 0, 0 };
    if (!d || !img || !img->px || !p || (max_out > 0 && !out) || max_out < 0 || img->w < 1 || img->h < 1 ||
        img->stride < img->w || img->w > d->max_w || img->h > d->max_h || p->upsample < 0 || p->upsample > d->max_up ||
        (p->path != HOG_FLOAT && p->path != HOG_FIXED) || !isfinite(p->adjust)) {
        if (stats) *stats = st;
        return -EINVAL;
    }
    const struct hog_model *m = d->m;
    const int fixed = p->path == HOG_FIXED;
    struct avb_grey cur = *img;
    if (p->upsample) {
        int uw, uh;
        up_size(img->w, img->h, &uw, &uh);
        if (fixed) hog_resize_fixed(d, img, d->up, uw, uh);
        else hog_resize_float(img, d->up, uw, uh);
        cur = (struct avb_grey){ d->up, uw, uh, uw };
    }
    /* Level count: dlib's rect_down loop on the image rectangle. */
    uint32_t levels = 0;
    {
        const double ratio = (m->pyr_n - 1.0) / m->pyr_n;
        long l = 0, t = 0, r = cur.w - 1, b = cur.h - 1;
        do {
            l = round_half_up(((double)l - 0.3) * ratio);
            t = round_half_up(((double)t - 0.3) * ratio);
            r = round_half_up(((double)r - 0.3) * ratio);
            b = round_half_up(((double)b - 0.3) * ratio);
            levels++;
        } while ((r >= l ? r - l + 1 : 0) >= m->min_w && (b >= t ? b - t + 1 : 0) >= m->min_h && levels < m->max_levels);
    }
    d->n_cand = d->n_dropped = 0;
    for (uint32_t lv = 0; lv < levels; lv++) {
        if (lv > 0) {
            const int ow = (int)(((long)(m->pyr_n - 1) * cur.w) / m->pyr_n), oh = (int)(((long)(m->pyr_n - 1) * cur.h) / m->pyr_n);
            if (ow < 1 || oh < 1) break;
            uint8_t *dst = d->lay[lv & 1];
            if (fixed) hog_resize_fixed(d, &cur, dst, ow, oh);
            else hog_resize_float(&cur, dst, ow, oh);
            cur = (struct avb_grey){ dst, ow, oh, ow };
        }
        struct hog_map map;
        hog_map_size(m, cur.w, cur.h, &map);
        st.levels++;
        if (!map.ph) continue;
        if (fixed) {
            memset(d->feat_q, 0, (size_t)map.ph * (size_t)map.pw * HOG_PLANES_PAD * sizeof(int16_t));
            hog_fhog_fixed(d, &cur, &map);
            hog_scan_fixed(d, &map, (int)lv, p->adjust, &st.positions);
        } else {
            for (int k = 0; k < HOG_PLANES; k++)
                memset(d->feat + (size_t)k * d->plane_floats, 0, (size_t)map.ph * (size_t)map.pw * sizeof(float));
            hog_fhog_float(d, &cur, &map);
            hog_scan_float(d, &map, (int)lv, p->adjust, &st.positions);
        }
    }
    st.candidates = d->n_cand;
    st.dropped = d->n_dropped;
    qsort(d->cand, d->n_cand, sizeof d->cand[0], cand_cmp);
    int n_kept = 0;
    for (uint32_t i = 0; i < d->n_cand && n_kept < HOG_MAX_KEPT; i++) {
        struct hog_box b;
        cand_rect(m, &d->cand[i], p->upsample, &b);
        int hit = 0;
        for (int k = 0; k < n_kept && !hit; k++) hit = overlaps(m, &d->kept[k], &b);
        if (!hit) d->kept[n_kept++] = b;
    }
    const int n = n_kept < max_out ? n_kept : max_out;
    if (n > 0) memcpy(out, d->kept, sizeof(*out) * (size_t)n);
    if (stats) *stats = st;
    return n;
}
