/* SPDX-License-Identifier: Apache-2.0 */
/* det_group.c — OpenCV groupRectangles semantics in integers, and the Haar -> dlib box map.
 *
 * Two raw hits are similar when every edge differs by at most eps * (min width + min height) / 2
 * with eps = 0.2; groups are the connected components of that relation (union-find). A group's
 * box is the rounded mean of its hits; groups of <= min_neighbors hits are dropped, and so is a
 * group lying inside another (within 0.2 of its size) that has more than max(3, n) hits (or any
 * such group when n < 3). O(n^2) over the raw hits of a sweep (<= DET_MAX_CANDIDATES). */
#include "detect/det_internal.h"
#include <string.h>

static int32_t uf_find(int32_t *lab, int32_t i)
{
    while (lab[i] != i) {
        lab[i] = lab[lab[i]];
        i = lab[i];
    }
    return i;
}

static int similar(const struct det_cand *a, const struct det_cand *b)
{
    int32_t mw = a->w < b->w ? a->w : b->w, mh = a->h < b->h ? a->h : b->h;
    int32_t lim = mw + mh; /* 10 * delta, delta = 0.2 * (mw + mh) / 2 */
#define DET_ABS(v) ((v) < 0 ? -(v) : (v))
    return 10 * DET_ABS(a->x - b->x) <= lim && 10 * DET_ABS(a->y - b->y) <= lim &&
           10 * DET_ABS(a->x + a->w - b->x - b->w) <= lim && 10 * DET_ABS(a->y + a->h - b->y - b->h) <= lim;
#undef DET_ABS
}

static int32_t rdiv(int64_t s, int32_t n) /* round(s / n), n > 0 */
{
    return (int32_t)(s >= 0 ? (2 * s + n) / (2 * n) : -((-2 * s + n) / (2 * n)));
}

int det_group(struct det *d, int min_neighbors, struct det_box *out, int max_out)
{
    const int32_t n = (int32_t)d->n_cand;
    struct det_cand *c = d->cand;
    int32_t *lab = d->label;
    if (n == 0) return 0;
    if (min_neighbors <= 0) { /* OpenCV returns the raw hits unchanged */
        int k = 0;
        for (int32_t i = 0; i < n && k < max_out; i++, k++)
            out[k] = (struct det_box){ c[i].x, c[i].y, c[i].w, c[i].h, 1, 0 };
        return k;
    }
    for (int32_t i = 0; i < n; i++) lab[i] = i;
    for (int32_t i = 0; i < n; i++)
        for (int32_t j = i + 1; j < n; j++)
            if (similar(&c[i], &c[j])) {
                int32_t a = uf_find(lab, i), b = uf_find(lab, j);
                if (a != b) lab[a > b ? a : b] = a < b ? a : b;
            }
    /* Classes numbered by first appearance; acc/count indexed by class. */
    int32_t ncls = 0;
    int32_t *cls_of_root = d->count; /* reused: root -> class, then overwritten by counts */
    for (int32_t i = 0; i < n; i++) cls_of_root[i] = -1;
    for (int32_t i = 0; i < n; i++) {
        int32_t r = uf_find(lab, i);
        if (cls_of_root[r] < 0) cls_of_root[r] = ncls++;
        lab[i] = r;
    }
    for (int32_t i = 0; i < n; i++) lab[i] = cls_of_root[lab[i]];
    memset(d->acc, 0, sizeof(int64_t) * 4 * (size_t)ncls);
    int32_t *cnt = d->count;
    memset(cnt, 0, sizeof(int32_t) * (size_t)ncls);
    for (int32_t i = 0; i < n; i++) {
        int64_t *a = d->acc + 4 * lab[i];
        a[0] += c[i].x; a[1] += c[i].y; a[2] += c[i].w; a[3] += c[i].h;
        cnt[lab[i]]++;
    }
    /* Mean boxes go back into the candidate array (the raw hits are no longer needed). */
    for (int32_t k = 0; k < ncls; k++) {
        const int64_t *a = d->acc + 4 * k;
        c[k] = (struct det_cand){ rdiv(a[0], cnt[k]), rdiv(a[1], cnt[k]), rdiv(a[2], cnt[k]), rdiv(a[3], cnt[k]) };
    }
    int nout = 0;
    for (int32_t i = 0; i < ncls; i++) {
        int32_t n1 = cnt[i];
        if (n1 <= min_neighbors) continue;
        const struct det_cand *r1 = &c[i];
        int32_t j;
        for (j = 0; j < ncls; j++) {
            int32_t n2 = cnt[j];
            if (j == i || n2 <= min_neighbors) continue;
            const struct det_cand *r2 = &c[j];
            int32_t dx = (2 * r2->w + 5) / 10, dy = (2 * r2->h + 5) / 10; /* round(0.2 * size) */
            if (r1->x >= r2->x - dx && r1->y >= r2->y - dy && r1->x + r1->w <= r2->x + r2->w + dx &&
                r1->y + r1->h <= r2->y + r2->h + dy && (n2 > (n1 > 3 ? n1 : 3) || n1 < 3))
                break;
        }
        if (j == ncls && nout < max_out)
            out[nout++] = (struct det_box){ r1->x, r1->y, r1->w, r1->h, n1, 0 };
    }
    return nout;
}

/* dlib's HOG box relative to our (OpenCV alt2) box, medians over the 40 faces of the shared photos
 * that both find (tests/detect/test_detect_dlib.cpp prints them): left +0.035 w, top +0.139 h,
 * side 0.926 w. The centre shift (-0.002 w, +0.102 h) agrees with docs/reference/
 * dlib-model-format.md#box-convention (+0.007, +0.105); its scale 0.898 (84-88 faces, other tooling) is 3%
 * smaller than ours, within the 1.2x size steps of dlib's HOG pyramid. In Q16. The LBP line is
 * measured the same way with lbpcascade_frontalface_improved (35 faces). */
struct hog_map { int32_t dx_q16, dy_q16, side_q16; };
static const struct hog_map k_hog_map[2] = {
    { 2294, 9110, 60686 }, /* Haar alt2: 0.035, 0.139, 0.926 */
    { -11600, -8454, 91095 }, /* LBP improved: -0.177, -0.129, 1.390 (35 faces; its box is the inner face) */
};

void det_box_to_dlib(const struct det_model *m, const struct det_box *box, struct det_box *dlib)
{
    const struct hog_map *k = &k_hog_map[m && m->lbp ? 1 : 0];
    struct det_box b = *box;
    int64_t side = ((int64_t)(box->w + box->h) * k->side_q16 + 65536) >> 17; /* mean side * scale */
    b.x = box->x + (int32_t)(((int64_t)box->w * k->dx_q16 + 32768) >> 16);
    b.y = box->y + (int32_t)(((int64_t)box->h * k->dy_q16 + 32768) >> 16);
    b.w = b.h = (int32_t)side;
    *dlib = b;
}
