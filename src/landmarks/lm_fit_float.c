/* SPDX-License-Identifier: Apache-2.0 */
/* lm_fit_float.c — the reference ERT path, following dlib 19.24 shape_predictor::operator() step by
 * step so that its integer points match dlib's (facts: docs/landmarks.md, section "float path"):
 *  - shape, leaves and the 2x2 similarity are float; the similarity itself is estimated in double
 *    (closed-form centred least squares, equal to dlib's Umeyama SVD after the cast to float);
 *  - a pool point is q = (m00*dx + m01*dy) + cur[anchor] in float, mapped to the image in double
 *    (left + q*(right-left)) and rounded with floor(v + 0.5); outside [0,w-1]x[0,h-1] reads 0;
 *  - a node goes left iff f1 - f2 > thresh (the blob's floor(thresh) gives the same decision for
 *    integer intensities); leaves are added in tree order in float.
 * Output: the integer view is exactly dlib's rounding of the double image point; q8 = rint(v*256).
 * Needs the reference blob (float section: lm_fit_float checks it). No allocation. */
#include "landmarks/lm_internal.h"
#include <math.h>
#include <string.h>

void lm_float_shape(const struct lm_model *m, const struct avb_grey *g, const struct lm_box *box, struct lm_shape *out)
{
    const uint8_t *img = g->px;
    const int w = g->w, h = g->h, stride = g->stride;
    const int P = LM_POINTS, P2 = 2 * LM_POINTS, L = m->leaves, T = m->trees;
    float cur[2 * LM_POINTS];
    uint8_t feat[LM_MAX_POOL], leaf[LM_MAX_TREES];
    const double bw = (double)box->right - box->left, bh = (double)box->bottom - box->top;
    const double left = box->left, top = box->top;
    memcpy(cur, m->mean_f, sizeof cur);

    for (int c = 0; c < m->cascades; c++) {
        double mx = 0, my = 0;
        for (int i = 0; i < P; i++) {
            mx += (double)cur[2 * i];
            my += (double)cur[2 * i + 1];
        }
        mx /= P;
        my /= P;
        double s1 = 0, s2 = 0;
        for (int i = 0; i < P; i++) {
            double fx = m->from_c[2 * i], fy = m->from_c[2 * i + 1];
            double x = (double)cur[2 * i] - mx, y = (double)cur[2 * i + 1] - my;
            s1 += fx * x + fy * y;
            s2 += fx * y - fy * x;
        }
        const float a = (float)(s1 / m->from_ss), b = (float)(s2 / m->from_ss), nb = (float)(-(s2 / m->from_ss));
        const uint8_t *anc = m->anchor + (size_t)c * m->pool;
        const float *df = m->delta_f + (size_t)c * m->pool * 2;
        for (int k = 0; k < m->pool; k++) {
            const float dx = df[2 * k], dy = df[2 * k + 1];
            const int j = anc[k];
            float qx = a * dx;
            qx += nb * dy;
            qx += cur[2 * j];
            float qy = b * dx;
            qy += a * dy;
            qy += cur[2 * j + 1];
            const double X = floor(bw * (double)qx + left + 0.5), Y = floor(bh * (double)qy + top + 0.5);
            feat[k] = (X >= 0 && X <= w - 1 && Y >= 0 && Y <= h - 1)
                          ? img[(size_t)Y * (size_t)stride + (size_t)X] : 0;
        }
        const uint32_t *tw = m->tree + (size_t)c * T * L;
        for (int t = 0; t < T; t++, tw += L) {
            int i = 0;
            for (int d = 0; d < m->depth; d++)
                i = 2 * i + 2 - ((int)feat[LM_NODE_I1(tw[i])] - (int)feat[LM_NODE_I2(tw[i])] > LM_NODE_THR(tw[i]));
            leaf[t] = (uint8_t)(i - m->nodes);
        }
        const float *base = m->leaf_f + (size_t)c * T * L * P2;
        for (int t = 0; t < T; t++) {
            const float *lv = base + ((size_t)t * L + leaf[t]) * P2;
            for (int e = 0; e < P2; e++)
                cur[e] += lv[e];
        }
    }
    for (int j = 0; j < P; j++) {
        double x = bw * (double)cur[2 * j] + left, y = bh * (double)cur[2 * j + 1] + top;
        x = x > 8e6 ? 8e6 : x < -8e6 ? -8e6 : x;           /* a diverged (or NaN) shape: keep the  */
        y = y > 8e6 ? 8e6 : y < -8e6 ? -8e6 : y;           /* int32 casts defined; never for a face */
        if (x != x || y != y)
            x = y = 0;
        out->px[j].x = (int32_t)floor(x + 0.5);
        out->px[j].y = (int32_t)floor(y + 0.5);
        out->q8[j].x = (int32_t)rint(x * 256.0);
        out->q8[j].y = (int32_t)rint(y * 256.0);
    }
}
