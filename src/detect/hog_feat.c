/* SPDX-License-Identifier: Apache-2.0 */
/* hog_feat.c — pyramid layers and fHOG features, float (dlib's arithmetic, operation for
 * operation) and fixed point (Q formats in hog.h).
 *
 * Facts from dlib 19.24 (image_transforms/interpolation.h, fhog.h; read, not copied):
 *  - resize_image(grey u8 -> grey u8, bilinear): scale (in-1)/(out-1) in double; the row
 *    position accumulates in double, the column position in float, 4 columns per block
 *    (float weights, ((tl + tr) + bl) + br, output (u8)(v + 0.5)); the columns after the
 *    first block whose right neighbour would leave the image go through a scalar tail (double
 *    row weights, float column weights, output truncated).
 *  - fHOG, cell 8: cells = round(size / 8); gradients by central differences inside a 1 px
 *    border; the orientation of the largest |dot| with 9 unit vectors (18 signed bins); the
 *    magnitude votes bilinearly into the 4 nearest cells. Pixels come in blocks of 8 (x = 1, 9,
 *    ... while x < visible - 7) that weigh as vy * (vx * v), then a scalar tail as (vy * vx) * v.
 *    Block energy: 4 sums of 2x2 cell energies (+1e-4); nn = 0.2 sqrt(.), n = 0.1 / nn; a
 *    feature = sum over the 4 blocks of min(h, nn) * n, summed as (b0 + b2) + (b1 + b3) (SSE2 and
 *    NEON order); the 4 texture features are 0.4714 x the per-block sums of the 18 signed ones. */
#pragma GCC optimize("tree-vectorize")
#include "detect/hog_internal.h"
#include <math.h>
#include <string.h>
#include "core/fixed.h"

static const float k_dir[9][2] = {
    { 1.0000f, 0.0000f }, { 0.9397f, 0.3420f }, { 0.7660f, 0.6428f }, { 0.500f, 0.8660f }, { 0.1736f, 0.9848f },
    { -0.1736f, 0.9848f }, { -0.5000f, 0.8660f }, { -0.7660f, 0.6428f }, { -0.9397f, 0.3420f },
};
/* The same unit vectors in Q14 for the fixed path. */
static const int32_t k_dir_q14[9][2] = {
    { 16384, 0 }, { 15396, 5603 }, { 12550, 10532 }, { 8192, 14189 }, { 2844, 16135 },
    { -2844, 16135 }, { -8192, 14189 }, { -12550, 10532 }, { -15396, 5603 },
};

static inline uint8_t px_at(const struct avb_grey *g, long x, long y) { return g->px[(size_t)y * (size_t)g->stride + (size_t)x]; }

void hog_resize_float(const struct avb_grey *in, uint8_t *out, int ow, int oh)
{
    const long iw = in->w, ih = in->h;
    const double xs = (double)(iw - 1) / (double)(ow - 1 > 1 ? ow - 1 : 1);
    const double ys = (double)(ih - 1) / (double)(oh - 1 > 1 ? oh - 1 : 1);
    double y = -ys;
    for (int r = 0; r < oh; r++) {
        y += ys;
        const long top = (long)floor(y);
        const long bottom = top + 1 < ih - 1 ? top + 1 : ih - 1;
        const double tb = y - (double)top;
        const float ftb = (float)tb, fitb = (float)(1 - tb), fxs4 = (float)(4 * xs);
        const double x0 = -4 * xs;
        float vx[4] = { (float)x0, (float)(x0 + xs), (float)(x0 + 2 * xs), (float)(x0 + 3 * xs) };
        uint8_t *o = out + (size_t)r * (size_t)ow;
        long c = 0;
        for (;; c += 4) {
            int32_t left[4];
            float lr[4];
            for (int k = 0; k < 4; k++) {
                vx[k] += fxs4;
                left[k] = (int32_t)vx[k];
                lr[k] = vx[k] - (float)left[k];
            }
            if (left[3] + 1 >= iw) break;
            for (int k = 0; k < 4; k++) {
                const float ilr = 1.0f - lr[k];
                const float tlf = fitb * ilr, trf = fitb * lr[k], blf = ftb * ilr, brf = ftb * lr[k];
                const float v = tlf * (float)px_at(in, left[k], top) + trf * (float)px_at(in, left[k] + 1, top) +
                                blf * (float)px_at(in, left[k], bottom) + brf * (float)px_at(in, left[k] + 1, bottom);
                o[c + k] = (uint8_t)((double)v + 0.5);
            }
        }
        double x = -xs + (double)c * xs;
        for (; c < ow; c++) {
            x += xs;
            const long left = (long)floor(x);
            const long right = left + 1 < iw - 1 ? left + 1 : iw - 1;
            const float lr = (float)(x - (double)left);
            const float a = (1 - lr) * (float)px_at(in, left, top) + lr * (float)px_at(in, right, top);
            const float b = (1 - lr) * (float)px_at(in, left, bottom) + lr * (float)px_at(in, right, bottom);
            const float v = (float)((1 - tb) * (double)a + tb * (double)b);
            o[c] = v <= 255.0f ? (v >= 0.0f ? (uint8_t)v : 0) : 255;
        }
    }
}

/* Bilinear in integers per pixel. The source positions and fractions are dlib's (the same float
 * accumulation as hog_resize_float, O(w + h) per layer, into d's column table); the fractions are
 * held in Q16, the four-pixel blend is exact in 64 bits (Q32) and rounded like dlib (its scalar tail
 * columns truncate). Pixels differ from the float layer only where dlib's value lies within
 * ~1e-5 of a rounding boundary. */
void hog_resize_fixed(struct hog *d, const struct avb_grey *in, uint8_t *out, int ow, int oh)
{
    const long iw = in->w, ih = in->h;
    const double xs = (double)(iw - 1) / (double)(ow - 1 > 1 ? ow - 1 : 1);
    const double ys = (double)(ih - 1) / (double)(oh - 1 > 1 ? oh - 1 : 1);
    int32_t *xl = d->xl;
    uint32_t *xw = d->xw;
    uint8_t *xr = d->xr;
    { /* column table, dlib's float positions */
        const float fxs4 = (float)(4 * xs);
        const double x0 = -4 * xs;
        float vx[4] = { (float)x0, (float)(x0 + xs), (float)(x0 + 2 * xs), (float)(x0 + 3 * xs) };
        long c = 0;
        for (;; c += 4) {
            int32_t left[4];
            for (int k = 0; k < 4; k++) {
                vx[k] += fxs4;
                left[k] = (int32_t)vx[k];
            }
            if (left[3] + 1 >= iw) break;
            for (int k = 0; k < 4; k++) {
                xl[c + k] = left[k];
                xw[c + k] = (uint32_t)lrint((double)(vx[k] - (float)left[k]) * 65536.0);
                xr[c + k] = 1;
            }
        }
        double x = -xs + (double)c * xs;
        for (; c < ow; c++) {
            x += xs;
            const long left = (long)floor(x);
            xl[c] = (int32_t)left;
            xw[c] = left + 1 < iw ? (uint32_t)lrint((double)(float)(x - (double)left) * 65536.0) : 0;
            xr[c] = 0;
        }
    }
    double y = -ys;
    for (int r = 0; r < oh; r++) {
        y += ys;
        const long top = (long)floor(y);
        const long bottom = top + 1 < ih - 1 ? top + 1 : ih - 1;
        const uint64_t fy = (uint64_t)lrint((y - (double)top) * 65536.0);
        const uint8_t *t = in->px + (size_t)top * (size_t)in->stride, *b = in->px + (size_t)bottom * (size_t)in->stride;
        uint8_t *o = out + (size_t)r * (size_t)ow;
        for (int c = 0; c < ow; c++) {
            const int32_t l = xl[c], rr = l + 1 < iw ? l + 1 : l;
            const uint32_t fx = xw[c];
            const uint64_t tv = (uint64_t)(t[l] * (65536u - fx) + t[rr] * fx);
            const uint64_t bv = (uint64_t)(b[l] * (65536u - fx) + b[rr] * fx);
            const uint64_t v = tv * (65536u - fy) + bv * fy; /* Q32 */
            o[c] = (uint8_t)((v + (xr[c] ? (1ull << 31) : 0)) >> 32);
        }
    }
}

void hog_map_size(const struct hog_model *m, int w, int h, struct hog_map *map)
{
    const int cnr = (int)((double)((float)h / (float)m->cell) + 0.5);
    const int cnc = (int)((double)((float)w / (float)m->cell) + 0.5);
    map->hog_nr = cnr - 2 > 0 ? cnr - 2 : 0;
    map->hog_nc = cnc - 2 > 0 ? cnc - 2 : 0;
    if (!map->hog_nr || !map->hog_nc) {
        map->hog_nr = map->hog_nc = map->ph = map->pw = 0;
        return;
    }
    map->ph = map->hog_nr + m->rows - 1;
    map->pw = map->hog_nc + m->cols - 1;
}

/* Orientation bin of gradient (gx, gy): dlib's snap to 18 directions, the float reference on
 * k_dir and the fixed-point one on k_dir_q14 (the same rule, written once). */
#define HOG_BIN_FN(name, T, dir)                                   \
    static inline int name(T gx, T gy)                             \
    {                                                              \
        T best = 0;                                                \
        int bo = 0;                                                \
        for (int o = 0; o < 9; o++) {                              \
            const T dot = gx * dir[o][0] + gy * dir[o][1];         \
            if (dot > best) { best = dot; bo = o; }                \
            else if (-dot > best) { best = -dot; bo = o + 9; }     \
        }                                                          \
        return bo;                                                 \
    }
HOG_BIN_FN(bin_float, float, k_dir)
HOG_BIN_FN(bin_fixed, int32_t, k_dir_q14)
#undef HOG_BIN_FN

void hog_bin_table(uint8_t *tab)
{
    for (int gy = -255; gy <= 255; gy++)
        for (int gx = -255; gx <= 255; gx++)
            tab[(size_t)(gy + 255) * HOG_BIN_SIDE + (size_t)(gx + 255)] = (uint8_t)bin_fixed(gx, gy);
}

static inline float sum4(const float v[4]) { return (v[0] + v[2]) + (v[1] + v[3]); }
static inline float minf(float a, float b) { return a < b ? a : b; }

void hog_fhog_float(struct hog *d, const struct avb_grey *img, const struct hog_map *map)
{
    const struct hog_model *m = d->m;
    const int cell = m->cell;
    const int cnr = map->hog_nr + 2, cnc = map->hog_nc + 2, hs = cnc + 2;
    float *hist = d->hist, *norm = d->norm;
    memset(hist, 0, sizeof(float) * 18 * (size_t)(cnr + 2) * (size_t)hs);
    const int vis_nr = (cnr * cell < img->h ? cnr * cell : img->h) - 1;
    const int vis_nc = (cnc * cell < img->w ? cnc * cell : img->w) - 1;
    for (int y = 1; y < vis_nr; y++) {
        const float yp = (float)(((double)(float)y + 0.5) / (double)(float)cell - 0.5);
        const int iyp = (int)floorf(yp);
        const float vy0 = yp - (float)iyp;
        const float vy1 = (float)(1.0 - (double)vy0);
        const uint8_t *row = img->px + (size_t)y * (size_t)img->stride;
        const uint8_t *up = row - img->stride, *dn = row + img->stride;
        float *h0 = hist + (size_t)(iyp + 1) * (size_t)hs * 18, *h1 = h0 + (size_t)hs * 18;
        /* dlib's 8-wide blocks start at x = 1, 9, ... while x < vis_nc - 7; per pixel in order. */
        int nblk = 0;
        while (1 + 8 * nblk < vis_nc - 7) nblk++;
        const int x_end = 1 + 8 * nblk;
        int x = 1;
        for (; x < x_end; x++) {
            const int gxi = (int)row[x + 1] - (int)row[x - 1], gyi = (int)dn[x] - (int)up[x];
            const float gx = (float)gxi, gy = (float)gyi;
            const float xp = ((float)x + 0.5f) / (float)cell + 0.5f;
            const int ixp = (int)xp;
            float vx0 = xp - (float)ixp, vx1 = 1.0f - vx0;
            const float v = sqrtf((float)(gxi * gxi + gyi * gyi));
            const int o = bin_float(gx, gy);
            vx1 *= v;
            vx0 *= v;
            h0[(size_t)ixp * 18 + o] += vy1 * vx1;
            h1[(size_t)ixp * 18 + o] += vy0 * vx1;
            h0[(size_t)(ixp + 1) * 18 + o] += vy1 * vx0;
            h1[(size_t)(ixp + 1) * 18 + o] += vy0 * vx0;
        }
        for (; x < vis_nc; x++) { /* dlib's scalar tail */
            const int gxi = (int)row[x + 1] - (int)row[x - 1], gyi = (int)dn[x] - (int)up[x];
            const float gx = (float)gxi, gy = (float)gyi;
            const int o = bin_float(gx, gy);
            const float v = sqrtf(gx * gx + gy * gy);
            const float xp = (float)(((double)x + 0.5) / (double)cell - 0.5);
            const int ixp = (int)floorf(xp);
            const float vx0 = xp - (float)ixp, vx1 = (float)(1.0 - (double)vx0);
            h0[(size_t)(ixp + 1) * 18 + o] += vy1 * vx1 * v;
            h1[(size_t)(ixp + 1) * 18 + o] += vy0 * vx1 * v;
            h0[(size_t)(ixp + 2) * 18 + o] += vy1 * vx0 * v;
            h1[(size_t)(ixp + 2) * 18 + o] += vy0 * vx0 * v;
        }
    }
    for (int r = 0; r < cnr; r++)
        for (int c = 0; c < cnc; c++) {
            const float *h = hist + ((size_t)(r + 1) * (size_t)hs + (size_t)(c + 1)) * 18;
            float n = 0;
            for (int o = 0; o < 9; o++) n += (h[o] + h[o + 9]) * (h[o] + h[o + 9]);
            norm[(size_t)r * (size_t)cnc + (size_t)c] = n;
        }
    /* Features into the padded planes (borders stay zero: cleared by the caller once per layer). */
    const int pr = (m->rows - 1) / 2, pc = (m->cols - 1) / 2;
    const size_t pw = (size_t)map->pw, plane = d->plane_floats;
    const float eps = 0.0001f;
    for (int y = 0; y < map->hog_nr; y++)
        for (int x = 0; x < map->hog_nc; x++) {
#define N(r, c) norm[(size_t)(r) * (size_t)cnc + (size_t)(c)]
            float nn[4], n[4], t[4] = { 0, 0, 0, 0 };
            const float z1[4] = { N(y + 1, x + 1), N(y, x + 1), N(y + 1, x), N(y, x) };
            const float z2[4] = { N(y + 1, x + 2), N(y, x + 2), N(y + 1, x + 1), N(y, x + 1) };
            const float z3[4] = { N(y + 2, x + 1), N(y + 1, x + 1), N(y + 2, x), N(y + 1, x) };
            const float z4[4] = { N(y + 2, x + 2), N(y + 1, x + 2), N(y + 2, x + 1), N(y + 1, x + 1) };
#undef N
            for (int k = 0; k < 4; k++) {
                nn[k] = 0.2f * sqrtf((((z1[k] + z2[k]) + z3[k]) + z4[k]) + eps);
                n[k] = 0.1f / nn[k];
            }
            const float *h = hist + ((size_t)(y + 2) * (size_t)hs + (size_t)(x + 2)) * 18;
            float *f = d->feat + (size_t)(y + pr) * pw + (size_t)(x + pc);
            for (int o = 0; o < 18; o += 3) {
                float a[4], b[4], c[4];
                for (int k = 0; k < 4; k++) {
                    a[k] = minf(h[o], nn[k]) * n[k];
                    b[k] = minf(h[o + 1], nn[k]) * n[k];
                    c[k] = minf(h[o + 2], nn[k]) * n[k];
                    t[k] += (a[k] + b[k]) + c[k];
                }
                f[(size_t)o * plane] = sum4(a);
                f[(size_t)(o + 1) * plane] = sum4(b);
                f[(size_t)(o + 2) * plane] = sum4(c);
            }
            for (int k = 0; k < 4; k++) t[k] *= (float)(2 * 0.2357);
            for (int o = 0; o < 9; o++) {
                float a[4];
                for (int k = 0; k < 4; k++) a[k] = minf(h[o] + h[o + 9], nn[k]) * n[k];
                f[(size_t)(18 + o) * plane] = sum4(a);
            }
            for (int k = 0; k < 4; k++) f[(size_t)(27 + k) * plane] = t[k];
        }
}

void hog_fhog_fixed(struct hog *d, const struct avb_grey *img, const struct hog_map *map)
{
    const struct hog_model *m = d->m;
    const int cnr = map->hog_nr + 2, cnc = map->hog_nc + 2, hs = cnc + 2;
    int32_t *hist = d->hist_q;
    int64_t *norm = d->norm_q;
    memset(hist, 0, sizeof(int32_t) * 18 * (size_t)(cnr + 2) * (size_t)hs);
    const int vis_nr = (cnr * 8 < img->h ? cnr * 8 : img->h) - 1;
    const int vis_nc = (cnc * 8 < img->w ? cnc * 8 : img->w) - 1;
    for (int y = 1; y < vis_nr; y++) {
        /* y + 0.5 in cells minus 0.5, in sixteenths: (2y - 7) / 16 */
        const int yp16 = 2 * y - 7, iyp = yp16 >> 4, vy0 = yp16 & 15, vy1 = 16 - vy0;
        const uint8_t *row = img->px + (size_t)y * (size_t)img->stride;
        const uint8_t *up = row - img->stride, *dn = row + img->stride;
        int32_t *h0 = hist + (size_t)(iyp + 1) * (size_t)hs * 18, *h1 = h0 + (size_t)hs * 18;
        for (int x = 1; x < vis_nc; x++) {
            const int32_t gx = (int32_t)row[x + 1] - (int32_t)row[x - 1], gy = (int32_t)dn[x] - (int32_t)up[x];
            const uint32_t len = (uint32_t)(gx * gx + gy * gy);
            if (!len) continue;
            const int32_t v_q6 = (int32_t)d->sqrt_q6[len];
            const int o = d->bin_q[(size_t)(gy + 255) * HOG_BIN_SIDE + (size_t)(gx + 255)]; /* bin_fixed(gx, gy) */
            const int xp16 = 2 * x - 7, ixp = (xp16 >> 4) + 1, vx0 = xp16 & 15, vx1 = 16 - vx0;
            const int32_t a1 = v_q6 * vx1, a0 = v_q6 * vx0; /* Q10 */
            h0[(size_t)ixp * 18 + o] += a1 * vy1;             /* Q14 */
            h1[(size_t)ixp * 18 + o] += a1 * vy0;
            h0[(size_t)(ixp + 1) * 18 + o] += a0 * vy1;
            h1[(size_t)(ixp + 1) * 18 + o] += a0 * vy0;
        }
    }
    for (int r = 0; r < cnr; r++)
        for (int c = 0; c < cnc; c++) {
            const int32_t *h = hist + ((size_t)(r + 1) * (size_t)hs + (size_t)(c + 1)) * 18;
            int64_t n = 0;
            for (int o = 0; o < 9; o++) n += (int64_t)(h[o] + h[o + 9]) * (h[o] + h[o + 9]);
            norm[(size_t)r * (size_t)cnc + (size_t)c] = n; /* Q28 */
        }
    const int pr = (m->rows - 1) / 2, pc = (m->cols - 1) / 2;
    const int64_t eps_q28 = 26844; /* 0.0001 * 2^28 */
    /* Each 2x2 block of cells normalises the 4 cells it covers: its square root and division once
     * per block, not once per cell (block (r, c) holds cells r..r+1 x c..c+1 of norm). */
    const int bnc = map->hog_nc + 1;
    for (int r = 0; r <= map->hog_nr; r++)
        for (int c = 0; c <= map->hog_nc; c++) {
#define N(rr, cc) norm[(size_t)(rr) * (size_t)cnc + (size_t)(cc)]
            const int64_t sb = N(r, c) + N(r, c + 1) + N(r + 1, c) + N(r + 1, c + 1);
#undef N
            int64_t nn = ((int64_t)avb_isqrt64((uint64_t)(sb + eps_q28)) * 13107 + 32768) >> 16; /* 0.2 Q16 */
            if (nn < 1) nn = 1;
            d->blk_nn[(size_t)r * (size_t)bnc + (size_t)c] = nn;
            d->blk_k[(size_t)r * (size_t)bnc + (size_t)c] = ((uint64_t)8192 << 32) / (5 * (uint64_t)nn);
        }
    for (int y = 0; y < map->hog_nr; y++)
        for (int x = 0; x < map->hog_nc; x++) {
            /* the cell's 4 blocks: below-right, above-right, below-left, above-left (dlib's order) */
            const size_t b0 = (size_t)(y + 1) * (size_t)bnc + (size_t)(x + 1), b1 = (size_t)y * (size_t)bnc + (size_t)(x + 1),
                         b2 = (size_t)(y + 1) * (size_t)bnc + (size_t)x, b3 = (size_t)y * (size_t)bnc + (size_t)x;
            const int64_t nn[4] = { d->blk_nn[b0], d->blk_nn[b1], d->blk_nn[b2], d->blk_nn[b3] };
            const uint64_t k[4] = { d->blk_k[b0], d->blk_k[b1], d->blk_k[b2], d->blk_k[b3] }; /* 0.1 * 2^14 / nn, Q32 */
            const int32_t *h = hist + ((size_t)(y + 2) * (size_t)hs + (size_t)(x + 2)) * 18;
            int16_t *f = d->feat_q + ((size_t)(y + pr) * (size_t)map->pw + (size_t)(x + pc)) * HOG_PLANES_PAD;
            int64_t tb[4] = { 0, 0, 0, 0 };
            for (int o = 0; o < 18; o++) {
                int64_t acc = 0;
                for (int l = 0; l < 4; l++) {
                    const int64_t mn = h[o] < nn[l] ? h[o] : nn[l];
                    const int64_t term = (int64_t)(((uint64_t)mn * k[l]) >> 32);
                    acc += term;
                    tb[l] += term;
                }
                f[o] = (int16_t)acc;
            }
            for (int o = 0; o < 9; o++) {
                int64_t acc = 0;
                const int64_t hv = (int64_t)h[o] + h[o + 9];
                for (int l = 0; l < 4; l++) {
                    const int64_t mn = hv < nn[l] ? hv : nn[l];
                    acc += (int64_t)(((uint64_t)mn * k[l]) >> 32);
                }
                f[18 + o] = (int16_t)acc;
            }
            for (int l = 0; l < 4; l++) f[27 + l] = (int16_t)((tb[l] * 30894 + 32768) >> 16); /* 0.4714 Q16 */
            f[31] = 0;
        }
}
