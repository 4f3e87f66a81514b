/* SPDX-License-Identifier: Apache-2.0 */
/* track.c — track slots, box rule, quality checks and drop rules (track.h). */
#include "track/track.h"
#include <errno.h>
#include <string.h>
#include "core/log.h"

/* Mean-shape extent of dlib's 68-point model in box units (docs/reference/dlib-model-format.md#what-the-real-file-holds). */
#define EXT_X_Q16 61678  /* 0.970579 - 0.029446 = 0.941133 */
#define EXT_Y_Q16 59440  /* 1.069708 - 0.162732 = 0.906976 */
#define MID_Y_Q16 40384  /* (0.162732 + 1.069708) / 2 = 0.616220 */

static const struct trk_params trk_defaults = {
    .max_faces = TRK_MAX_FACES,
    .lost_frames = 5,
    .confirm_frames = 0,
    .img_w = 640,
    .img_h = 480,
    .max_scale_q16 = 85197, /* 1.3 */
    .max_jump_q16 = 32768,  /* 0.5 box sides */
    .max_shape_q16 = 16384, /* 0.25 IOD */
    .new_iou_pct = 25,
    .dup_iou_pct = 50,
    .iod_min_mm = 60,
    .iod_max_mm = 130,
    .max_dz_mm = 150,
    .z_min_mm = AVB_DEPTH_MIN_MM, .z_max_mm = AVB_DEPTH_MAX_MM,
    .fx_q8 = 525 * 256,
    .euro.min_cutoff_q16 = 32768, /* 0.5 Hz */
    .euro.beta_q16 = 3277,        /* 0.05 per px/s */
    .euro.d_cutoff_q16 = 65536,   /* 1.0 Hz */
    .reanchor_frames = 10,
    .reanchor_q16 = 5243,         /* 0.08 IOD */
    .reid_ms = 2000,
    .reid_dist_q16 = 98304,       /* 1.5 box sides */
    .reid_sig_ms = 20000,
    .reid_sig_q16 = 52429,        /* 0.80 */
    .reid_place_sig_q16 = 32768,  /* 0.50 */
};

void trk_params_default(struct trk_params *p)
{
    *p = trk_defaults;
}

int trk_init(struct trk *t, const struct trk_params *p)
{
    const char *bad = NULL;
    if (!t || !p) return -EINVAL;
    if (p->max_faces < 1 || p->max_faces > TRK_MAX_FACES) bad = "max_faces (1..TRK_MAX_FACES)";
    else if (p->lost_frames < 1) bad = "lost_frames (>= 1)";
    else if (p->confirm_frames < 0) bad = "confirm_frames (>= 0)";
    else if (p->img_w < 16 || p->img_h < 16) bad = "img_w/img_h";
    else if (p->max_scale_q16 <= Q16_ONE) bad = "max_scale_q16 (> 1.0)";
    else if (p->max_jump_q16 <= 0 || p->max_shape_q16 <= 0) bad = "max_jump_q16/max_shape_q16 (> 0)";
    else if (p->new_iou_pct < 1 || p->new_iou_pct > 100 || p->dup_iou_pct < 1 || p->dup_iou_pct > 100) bad = "iou percentages";
    else if (p->iod_min_mm >= p->iod_max_mm || p->z_min_mm >= p->z_max_mm || p->fx_q8 <= 0) bad = "depth limits / fx_q8";
    else if (p->euro.min_cutoff_q16 <= 0 || p->euro.beta_q16 < 0 || p->euro.d_cutoff_q16 <= 0) bad = "euro parameters";
    else if (p->reanchor_frames < 0 || p->reanchor_q16 <= 0) bad = "reanchor_frames (>= 0) / reanchor_q16 (> 0)";
    else if (p->reid_ms < 0 || p->reid_dist_q16 <= 0) bad = "reid_ms (>= 0) / reid_dist_q16 (> 0)";
    else if (p->reid_sig_ms < 0 || p->reid_sig_q16 <= 0 || p->reid_sig_q16 > Q16_ONE || p->reid_place_sig_q16 < 0 ||
             p->reid_place_sig_q16 > p->reid_sig_q16)
        bad = "reid_sig_ms (>= 0) / reid_sig_q16 (0..1] / reid_place_sig_q16 (0..reid_sig_q16)";
    if (bad) {
        LOG_E("track", "init: bad parameter %s", bad);
        return -EINVAL;
    }
    memset(t, 0, sizeof *t);
    t->p = *p;
    t->next_id = 1;
    return 0;
}

void trk_reset(struct trk *t)
{
    for (int i = 0; i < TRK_MAX_FACES; i++) memset(&t->face[i], 0, sizeof t->face[i]);
    memset(t->lost, 0, sizeof t->lost); /* a scene cut: nobody comes back */
}

int trk_count(const struct trk *t)
{
    int n = 0;
    for (int i = 0; i < TRK_MAX_FACES; i++) n += t->face[i].id != 0;
    return n;
}

void trk_box_from_shape(const struct lm_px_q8 *pts, struct lm_box *box)
{
    int32_t x0 = pts[0].x, x1 = pts[0].x, y0 = pts[0].y, y1 = pts[0].y;
    for (int i = 1; i < LM_POINTS; i++) {
        if (pts[i].x < x0) x0 = pts[i].x;
        if (pts[i].x > x1) x1 = pts[i].x;
        if (pts[i].y < y0) y0 = pts[i].y;
        if (pts[i].y > y1) y1 = pts[i].y;
    }
    int64_t sx = avb_div_round((int64_t)(x1 - x0) * 65536, EXT_X_Q16);
    int64_t sy = avb_div_round((int64_t)(y1 - y0) * 65536, EXT_Y_Q16);
    int64_t side = (sx + sy) / 2; /* px Q8 */
    int64_t cx = ((int64_t)x0 + x1) / 2, cy = ((int64_t)y0 + y1) / 2;
    int64_t left = cx - side / 2, top = cy - avb_rshift_round(side * MID_Y_Q16, 16);
    box->left = (int32_t)avb_rshift_round(left, 8);
    box->top = (int32_t)avb_rshift_round(top, 8);
    int32_t s = (int32_t)avb_rshift_round(side, 8);
    if (s < 1) s = 1;
    box->right = box->left + s;
    box->bottom = box->top + s;
}

int trk_iou_pct(const struct lm_box *a, const struct lm_box *b)
{
    int64_t ix = (int64_t)(a->right < b->right ? a->right : b->right) - (a->left > b->left ? a->left : b->left) + 1;
    int64_t iy = (int64_t)(a->bottom < b->bottom ? a->bottom : b->bottom) - (a->top > b->top ? a->top : b->top) + 1;
    if (ix <= 0 || iy <= 0) return 0;
    int64_t inter = ix * iy;
    int64_t aa = (int64_t)(a->right - a->left + 1) * (a->bottom - a->top + 1);
    int64_t ab = (int64_t)(b->right - b->left + 1) * (b->bottom - b->top + 1);
    return (int)(inter * 100 / (aa + ab - inter));
}

int trk_begin(struct trk *t, uint64_t t_ns)
{
    if (!t) return -EINVAL;
    t->t_ns = t_ns;
    t->in_frame = 1;
    for (int i = 0; i < TRK_MAX_FACES; i++) t->face[i].observed = 0;
    return 0;
}

int trk_box(const struct trk *t, int slot, struct lm_box *box)
{
    if (!t || !box || slot < 0 || slot >= TRK_MAX_FACES) return -EINVAL;
    if (!t->face[slot].id) return -ENOENT;
    *box = t->face[slot].box;
    return 0;
}

static void box_shift(struct lm_box *b, const int32_t vel_q8[2])
{
    int32_t dx = (int32_t)avb_rshift_round(vel_q8[0], 8), dy = (int32_t)avb_rshift_round(vel_q8[1], 8);
    b->left += dx; b->right += dx;
    b->top += dy; b->bottom += dy;
}

/* Median depth (mm) at the inner landmarks (single pixels), 0 when none is valid. */
static int32_t shape_depth(const struct trk_params *p, const struct lm_px_q8 *pts, const struct avb_depth *d)
{
    uint16_t v[LM_POINTS];
    int n = 0;
    for (int i = 17; i < LM_POINTS; i++) {
        int32_t u = (int32_t)avb_rshift_round(pts[i].x, 8), w = (int32_t)avb_rshift_round(pts[i].y, 8);
        if (u < 0 || w < 0 || u >= d->w || w >= d->h) continue;
        uint16_t z = d->mm[(size_t)w * (size_t)d->stride + (size_t)u];
        if (z < p->z_min_mm || z > p->z_max_mm) continue;
        int k = n++;
        while (k > 0 && v[k - 1] > z) { v[k] = v[k - 1]; k--; }
        v[k] = z;
    }
    return n ? v[n / 2] : 0;
}

static int64_t iod_q8(const struct lm_px_q8 *pts)
{
    int64_t dx = pts[45].x - pts[36].x, dy = pts[45].y - pts[36].y;
    return avb_isqrt64((uint64_t)(dx * dx + dy * dy));
}

/* Depth checks shared by observe and add; 0 or TRK_BAD_DEPTH. */
static int depth_check(const struct trk_params *p, const struct lm_px_q8 *pts, const struct avb_depth *d, int32_t *z)
{
    *z = 0;
    if (!d || !d->mm) return 0;
    *z = shape_depth(p, pts, d);
    if (!*z) return TRK_BAD_DEPTH;
    int64_t iod_mm = avb_div_round(iod_q8(pts) * *z, p->fx_q8); /* px Q8 x mm / px Q8 */
    if (iod_mm < p->iod_min_mm || iod_mm > p->iod_max_mm) return TRK_BAD_DEPTH;
    return 0;
}

/* A shape a face can start or restart from: the centre of its box (nb) inside the image and its depth
 * usable (z, 0 without depth). 0 or -EBADMSG. */
static int fresh_check(const struct trk *t, const struct lm_px_q8 *pts, const struct avb_depth *d, struct lm_box *nb,
                       int32_t *z)
{
    trk_box_from_shape(pts, nb);
    int64_t ncx = ((int64_t)nb->left + nb->right) / 2, ncy = ((int64_t)nb->top + nb->bottom) / 2;
    if (ncx < 0 || ncy < 0 || ncx >= t->p.img_w || ncy >= t->p.img_h) return -EBADMSG;
    if (depth_check(&t->p, pts, d, z)) return -EBADMSG;
    return 0;
}

/* Similarity-aligned RMS difference of two shapes, squared, px Q8 squared (int64). */
static int64_t shape_change2(const struct lm_px_q8 *a, const struct lm_px_q8 *b)
{
    int64_t ca[2] = { 0, 0 }, cb[2] = { 0, 0 };
    for (int i = 0; i < LM_POINTS; i++) { ca[0] += a[i].x; ca[1] += a[i].y; cb[0] += b[i].x; cb[1] += b[i].y; }
    for (int k = 0; k < 2; k++) { ca[k] /= LM_POINTS; cb[k] /= LM_POINTS; }
    int64_t saa = 0, sd = 0, sc = 0;
    for (int i = 0; i < LM_POINTS; i++) {
        int64_t ax = a[i].x - ca[0], ay = a[i].y - ca[1], bx = b[i].x - cb[0], by = b[i].y - cb[1];
        saa += ax * ax + ay * ay;
        sd += ax * bx + ay * by;
        sc += ax * by - ay * bx;
    }
    if (saa <= 0) return INT64_MAX;
    int64_t s = avb_div_round(sd * 256, saa), r = avb_div_round(sc * 256, saa); /* Q8 */
    int64_t e2 = 0;
    for (int i = 0; i < LM_POINTS; i++) {
        int64_t ax = a[i].x - ca[0], ay = a[i].y - ca[1], bx = b[i].x - cb[0], by = b[i].y - cb[1];
        int64_t ex = bx - avb_rshift_round(s * ax - r * ay, 8), ey = by - avb_rshift_round(r * ax + s * ay, 8);
        e2 += ex * ex + ey * ey;
    }
    return e2 / LM_POINTS;
}

static void accept(struct trk *t, struct trk_face *f, const struct lm_shape *s, int32_t z, int first)
{
    struct lm_box nb;
    trk_box_from_shape(s->q8, &nb);
    int32_t c[2] = { (nb.left + nb.right) * 128, (nb.top + nb.bottom) * 128 }; /* centre, px Q8 */
    if (!first) {
        /* move per frame since the last accepted fit (coasted frames in between); a move against
         * the velocity (a reversal, or a fit that jittered back) restarts it from zero instead of
         * averaging, so the prediction never overshoots a turning face by more than one move */
        int32_t k = (int32_t)f->bad_frames + 1;
        for (int i = 0; i < 2; i++) {
            int32_t m = (c[i] - f->c_q8[i]) / k;
            f->vel_q8[i] = (int64_t)m * f->vel_q8[i] < 0 ? 0 : (f->vel_q8[i] + m) / 2;
        }
        f->since_anchor++;
    } else {
        f->since_anchor = 0;
        f->drift_q16 = -1;
    }
    f->c_q8[0] = c[0];
    f->c_q8[1] = c[1];
    q16_t te = 0;
    if (!first && t->t_ns > f->t_ns) {
        uint64_t dt = t->t_ns - f->t_ns;
        te = dt >= 1000000000ull ? Q16_ONE : (q16_t)((dt * 65536 + 500000000ull) / 1000000000ull);
    }
    if (first) memset(f->euro, 0, sizeof f->euro);
    for (int i = 0; i < LM_POINTS; i++) {
        int32_t x = trk_euro_step(&f->euro[2 * i], &t->p.euro, s->q8[i].x * 256, te);
        int32_t y = trk_euro_step(&f->euro[2 * i + 1], &t->p.euro, s->q8[i].y * 256, te);
        f->smooth[i].x = (int32_t)avb_rshift_round(x, 8);
        f->smooth[i].y = (int32_t)avb_rshift_round(y, 8);
    }
    f->raw = *s;
    f->raw_side = nb.right - nb.left;
    f->box = nb;
    box_shift(&f->box, f->vel_q8);
    f->z_mm = z;
    f->t_ns = t->t_ns;
    f->bad_frames = 0;
    f->state = TRK_ACTIVE;
}

static void coast(struct trk_face *f, int why)
{
    f->bad_frames++;
    f->last_bad = (uint32_t)why;
    f->state = TRK_COASTING;
    box_shift(&f->box, f->vel_q8);
    /* no measurement: the velocity fades (a bad fit's slide is not carried on for long) */
    f->vel_q8[0] /= 2;
    f->vel_q8[1] /= 2;
}

/* ---- re-identification: recently lost tracks ---- */

static void lost_push(struct trk *t, const struct trk_face *f)
{
    if (!t->p.reid_ms) return;
    int k = 0;
    for (int i = 1; i < TRK_LOST_MAX; i++) /* a free entry, else the oldest */
        if (t->lost[k].id && (!t->lost[i].id || t->lost[i].t_ns < t->lost[k].t_ns)) k = i;
    struct trk_lost *e = &t->lost[k];
    e->id = f->id;
    e->c_q8[0] = f->c_q8[0];
    e->c_q8[1] = f->c_q8[1];
    e->side = f->raw_side;
    e->z_mm = f->z_mm;
    e->t_ns = f->t_ns;
    e->sig = f->sig;
}

#define SIG_PER_SIDE_Q16 1311 /* 0.02 of correlation per box side of distance */
#define SIG_IOD_PCT 15        /* physical IODs agree within this */

/* The place rule: lost at most reid_ms ago, within reid_dist_q16 box sides (d2: squared centre
 * distance, px Q8 squared), side within max_scale_q16, depth (both known) within max_dz_mm. */
static int place_ok(const struct trk *t, const struct trk_lost *e, int64_t d2, int32_t side, int32_t big, int32_t z)
{
    if (t->t_ns > e->t_ns + (uint64_t)t->p.reid_ms * 1000000ull) return 0;
    if ((int64_t)side * 65536 > (int64_t)e->side * t->p.max_scale_q16 || (int64_t)e->side * 65536 > (int64_t)side * t->p.max_scale_q16)
        return 0;
    if (z && e->z_mm && (z - e->z_mm > t->p.max_dz_mm || e->z_mm - z > t->p.max_dz_mm)) return 0;
    int64_t lim = avb_rshift_round((int64_t)big * 256 * t->p.reid_dist_q16, 16);
    return d2 <= lim * lim;
}

/* The id a new face at centre c (px Q8), side (px), depth z (0 = none), signature sig (NULL or
 * n = 0: none) takes back, or 0. */
static uint32_t lost_match(struct trk *t, const int32_t c[2], int32_t side, int32_t z, const struct trk_sig *sig)
{
    int best = -1;
    int64_t best_key = 0; /* larger is better */
    const uint64_t window = (uint64_t)t->p.reid_ms * 1000000ull, sig_window = (uint64_t)t->p.reid_sig_ms * 1000000ull;
    const int use_sig = sig && sig->n > 0 && t->p.reid_sig_ms > 0;
    for (int i = 0; i < TRK_LOST_MAX; i++) {
        struct trk_lost *e = &t->lost[i];
        if (!e->id) continue;
        uint64_t keep = window > sig_window ? window : sig_window;
        if (t->t_ns > e->t_ns + keep) { e->id = 0; continue; } /* expired */
        int64_t dx = c[0] - e->c_q8[0], dy = c[1] - e->c_q8[1], d2 = dx * dx + dy * dy;
        int32_t big = side > e->side ? side : e->side;
        if (use_sig && e->sig.n > 0) {
            /* appearance, wherever the face is now */
            if (t->t_ns > e->t_ns + sig_window) continue;
            if (sig->iod_mm && e->sig.iod_mm &&
                (sig->iod_mm * 100 > e->sig.iod_mm * (100 + SIG_IOD_PCT) || e->sig.iod_mm * 100 > sig->iod_mm * (100 + SIG_IOD_PCT)))
                continue;
            q16_t sim = trk_sig_similarity(sig, &e->sig);
            if (sim < t->p.reid_sig_q16) {
                /* not the same look: the place rule may still give it back when the look is not
                 * clearly another's (an expression or a turn changes it) */
                if (sim >= t->p.reid_place_sig_q16 && place_ok(t, e, d2, side, big, z)) {
                    int64_t key = -(int64_t)65536 - d2 / 65536;
                    if (best < 0 || key > best_key) { best = i; best_key = key; }
                }
                continue;
            }
            int64_t sides_q16 = big > 0 ? ((int64_t)avb_isqrt64((uint64_t)d2) << 8) / big : 0; /* px Q8 / px -> Q16 */
            if (sides_q16 > 10 * 65536) sides_q16 = 10 * 65536;
            int64_t key = sim - ((sides_q16 * SIG_PER_SIDE_Q16) >> 16);
            if (best < 0 || key > best_key) { best = i; best_key = key; }
            continue;
        }
        /* the place rule (no signature on one side) */
        if (!place_ok(t, e, d2, side, big, z)) continue;
        int64_t key = -(int64_t)65536 - d2 / 65536; /* below every appearance match, nearer first */
        if (best < 0 || key > best_key) { best = i; best_key = key; }
    }
    if (best < 0) return 0;
    uint32_t id = t->lost[best].id;
    t->lost[best].id = 0;
    t->reids++;
    return id;
}

int trk_observe(struct trk *t, int slot, const struct lm_shape *s, const struct avb_depth *d)
{
    if (!t || !s || slot < 0 || slot >= TRK_MAX_FACES || !t->in_frame) return -EINVAL;
    struct trk_face *f = &t->face[slot];
    if (!f->id) return -ENOENT;
    if (f->observed) return -EALREADY;
    f->observed = 1;
    int bad = 0;
    struct lm_box nb;
    trk_box_from_shape(s->q8, &nb);
    int32_t side_old = f->box.right - f->box.left, side_new = nb.right - nb.left;
    int64_t ncx = ((int64_t)nb.left + nb.right) / 2, ncy = ((int64_t)nb.top + nb.bottom) / 2;
    if (ncx < 0 || ncy < 0 || ncx >= t->p.img_w || ncy >= t->p.img_h) bad |= TRK_BAD_OUTSIDE;
    if ((int64_t)side_new * 65536 > (int64_t)side_old * t->p.max_scale_q16 ||
        (int64_t)side_old * 65536 > (int64_t)side_new * t->p.max_scale_q16)
        bad |= TRK_BAD_DRIFT;
    int64_t dx = (nb.left + nb.right) - (f->box.left + f->box.right), dy = (nb.top + nb.bottom) - (f->box.top + f->box.bottom);
    int64_t lim = avb_rshift_round((int64_t)2 * side_old * t->p.max_jump_q16, 16); /* doubled centres */
    if (dx * dx + dy * dy > lim * lim) bad |= TRK_BAD_DRIFT;
    int64_t iod = iod_q8(f->raw.q8), ms = avb_rshift_round(iod * t->p.max_shape_q16, 16);
    if (shape_change2(f->raw.q8, s->q8) > ms * ms) bad |= TRK_BAD_SHAPE;
    int32_t z = 0;
    bad |= depth_check(&t->p, s->q8, d, &z);
    if (!bad && z && f->z_mm && (z - f->z_mm > t->p.max_dz_mm || f->z_mm - z > t->p.max_dz_mm)) bad |= TRK_BAD_DEPTH;
    f->age++;
    if (bad) {
        coast(f, bad);
        return 1;
    }
    accept(t, f, s, z, 0);
    return 0;
}

int trk_detect_wanted(const struct trk *t)
{
    if (trk_count(t) < t->p.max_faces) return 1;
    if (t->p.confirm_frames > 0)
        for (int i = 0; i < TRK_MAX_FACES; i++)
            if (t->face[i].id && 2 * t->face[i].since_confirm >= (uint32_t)t->p.confirm_frames) return 1;
    return 0;
}

int trk_is_new(struct trk *t, const struct lm_box *det)
{
    int is_new = 1;
    int32_t cx = (det->left + det->right) / 2, cy = (det->top + det->bottom) / 2;
    for (int i = 0; i < TRK_MAX_FACES; i++) {
        struct trk_face *f = &t->face[i];
        if (!f->id) continue;
        int inside = cx >= f->box.left && cx <= f->box.right && cy >= f->box.top && cy <= f->box.bottom;
        if (inside || trk_iou_pct(det, &f->box) >= t->p.new_iou_pct) {
            f->since_confirm = 0;
            is_new = 0;
        }
    }
    return is_new;
}

int trk_add(struct trk *t, const struct lm_box *box, const struct lm_shape *s, const struct avb_depth *d)
{
    return trk_add_sig(t, box, s, d, NULL);
}

void trk_sig_update(struct trk *t, int slot, const struct trk_sig *sig)
{
    if (!t || !sig || slot < 0 || slot >= TRK_MAX_FACES || !t->face[slot].id) return;
    trk_sig_blend(&t->face[slot].sig, sig);
}

int trk_add_sig(struct trk *t, const struct lm_box *box, const struct lm_shape *s, const struct avb_depth *d,
                const struct trk_sig *sig)
{
    if (!t || !box || !s) return -EINVAL;
    if (trk_count(t) >= t->p.max_faces) return -ENOSPC;
    int slot = -1;
    for (int i = 0; i < TRK_MAX_FACES && slot < 0; i++)
        if (!t->face[i].id) slot = i;
    if (slot < 0) return -ENOSPC;
    struct lm_box nb;
    int32_t z;
    if (fresh_check(t, s->q8, d, &nb, &z)) return -EBADMSG;
    struct trk_face *f = &t->face[slot];
    memset(f, 0, sizeof *f);
    int32_t c[2] = { (nb.left + nb.right) * 128, (nb.top + nb.bottom) * 128 };
    f->id = lost_match(t, c, nb.right - nb.left, z, sig);
    if (sig && sig->n) f->sig = *sig;
    if (!f->id) {
        f->id = t->next_id++;
        if (!t->next_id) t->next_id = 1;
    }
    f->box = *box;
    f->observed = 1;
    accept(t, f, s, z, 1);
    return slot;
}

int trk_end(struct trk *t)
{
    if (!t) return -EINVAL;
    for (int i = 0; i < TRK_MAX_FACES; i++) {
        struct trk_face *f = &t->face[i];
        if (!f->id) continue;
        if (!f->observed) { f->age++; coast(f, TRK_BAD_MISSED); }
        f->since_confirm++;
    }
    for (int i = 0; i < TRK_MAX_FACES; i++) {
        struct trk_face *f = &t->face[i];
        if (!f->id) continue;
        if (f->bad_frames >= (uint32_t)t->p.lost_frames) {
            lost_push(t, f); /* lost: it may come back */
            memset(f, 0, sizeof *f);
        } else if (t->p.confirm_frames > 0 && f->since_confirm > (uint32_t)t->p.confirm_frames)
            memset(f, 0, sizeof *f); /* never confirmed: not a face, not remembered */
    }
    for (int i = 0; i < TRK_MAX_FACES; i++)
        for (int j = 0; j < TRK_MAX_FACES; j++) {
            struct trk_face *a = &t->face[i], *b = &t->face[j];
            if (i == j || !a->id || !b->id) continue;
            /* Two accepted fits on one face: the younger track goes. A coasting track over another
             * face (hidden behind it) is left alone: it recovers or runs out of lost_frames. */
            if (a->state != TRK_ACTIVE || b->state != TRK_ACTIVE || b->id < a->id) continue;
            if (trk_iou_pct(&a->box, &b->box) > t->p.dup_iou_pct) memset(b, 0, sizeof *b);
        }
    t->in_frame = 0;
    return trk_count(t);
}

/* ---- re-anchoring ---- */

int trk_reanchor_due(const struct trk *t)
{
    if (!t || t->p.reanchor_frames <= 0) return -1;
    int best = -1;
    /* a track that went bad this frame first (its fit slid off: recover it from a detection
     * before it is lost), then the longest-unchecked accepted one */
    for (int i = 0; i < TRK_MAX_FACES && best < 0; i++)
        if (t->face[i].id && t->face[i].state == TRK_COASTING && t->face[i].observed) best = i;
    if (best >= 0) return best;
    for (int i = 0; i < TRK_MAX_FACES; i++) {
        const struct trk_face *f = &t->face[i];
        if (!f->id || f->state != TRK_ACTIVE || f->since_anchor < (uint32_t)t->p.reanchor_frames) continue;
        if (best < 0 || f->since_anchor > t->face[best].since_anchor) best = i;
    }
    return best;
}

int trk_search_box(const struct trk *t, int slot, struct lm_box *roi)
{
    if (!t || !roi || slot < 0 || slot >= TRK_MAX_FACES) return -EINVAL;
    const struct trk_face *f = &t->face[slot];
    if (!f->id) return -ENOENT;
    int32_t m = f->box.right - f->box.left; /* recovery: the box may have slid off by a side */
    if (f->state != TRK_COASTING) m /= 2;   /* a periodic check: the face is on the box */
    roi->left = f->box.left - m < 0 ? 0 : f->box.left - m;
    roi->top = f->box.top - m < 0 ? 0 : f->box.top - m;
    roi->right = f->box.right + m >= t->p.img_w ? t->p.img_w - 1 : f->box.right + m;
    roi->bottom = f->box.bottom + m >= t->p.img_h ? t->p.img_h - 1 : f->box.bottom + m;
    return roi->right > roi->left && roi->bottom > roi->top ? 0 : -ENOENT;
}

int trk_reanchor(struct trk *t, int slot, const struct lm_box *det, const struct lm_shape *fresh, const struct avb_depth *d)
{
    if (!t || slot < 0 || slot >= TRK_MAX_FACES) return -EINVAL;
    struct trk_face *f = &t->face[slot];
    if (!f->id) return -ENOENT;
    if (!det || !fresh) { /* nothing found on the track: look again in half the interval */
        f->since_anchor = (uint32_t)t->p.reanchor_frames / 2;
        return 0;
    }
    f->since_anchor = 0;
    f->since_confirm = 0;
    int64_t iod = iod_q8(fresh->q8), sum = 0;
    for (int i = 0; i < LM_POINTS; i++) {
        int64_t dx = f->raw.q8[i].x - fresh->q8[i].x, dy = f->raw.q8[i].y - fresh->q8[i].y;
        sum += avb_isqrt64((uint64_t)(dx * dx + dy * dy));
    }
    if (iod <= 0) return -EBADMSG;
    f->drift_q16 = (q16_t)avb_div_round(sum * 65536, iod * LM_POINTS);
    int recover = f->state == TRK_COASTING; /* no good fit this frame: the fresh one is all there is */
    if (!recover && f->drift_q16 <= t->p.reanchor_q16) return 0;
    struct lm_box nb;
    int32_t z;
    if (fresh_check(t, fresh->q8, d, &nb, &z)) return -EBADMSG;
    if (recover && z && f->z_mm && (z - f->z_mm > t->p.max_dz_mm || f->z_mm - z > t->p.max_dz_mm)) return -EBADMSG;
    /* the fresh fit replaces the drifted one: smoothing restarts there, velocity and id stay */
    q16_t drift = f->drift_q16;
    accept(t, f, fresh, z, 1);
    f->drift_q16 = drift;
    f->reanchors++;
    t->reanchors++;
    return 1;
}
