/* SPDX-License-Identifier: Apache-2.0 */
/* au.c — the AU engine in fixed point (au.h; the equations are in docs/au.md). */
#include "au/au.h"
#include <errno.h>
#include <string.h>
#include "core/log.h"

#define Q16C(x) ((q16_t)((x) * 65536.0 + ((x) >= 0 ? 0.5 : -0.5)))

const struct au_measure_info au_measures[AU_N_MEAS] = {
#define AU_MEAS(id, nm, kind, side, a0, a1, a2, b0, b1, b2, cp, cn, pmin, prest, pmax) \
    { nm, kind, side, { a0, a1, a2 }, { b0, b1, b2 }, AU_CH_##cp, AU_CH_##cn, pmin, prest, pmax, \
      Q16C(pmin), Q16C(prest), Q16C(pmax) },
#include "au/au_measures.def"
#undef AU_MEAS
};

const struct au_channel_info au_channels[AU_N_CH] = {
#define AU_CH(id, facs, side, nm) { nm, facs, side },
#include "au/au_channels.def"
#undef AU_CH
};

const struct au_arkit_info au_arkit[AU_ARKIT_N] = {
#define ARKIT(nm, c0, g0, c1, g1, c2, g2) { #nm, { AU_CH_##c0, AU_CH_##c1, AU_CH_##c2 }, { g0, g1, g2 } },
#include "../../config/arkit.def"
#undef ARKIT
};

/* The learnt rows come first, the head angles last (checked in au_open). */
#define AU_N_LEARN (AU_M_YAW)

#define GAIN_ONE ((uint64_t)1 << 32)
#define GAIN_RENORM ((uint64_t)1 << 36)   /* at 16x the bins are shifted down by 4 bits */
#define SIGMA0_Q16 793                     /* 0.5 px at near_mm 800 over 525 px x 62.9 mm IOD */

struct au_person {
    uint32_t id;
    int used;
    int observed;                 /* measured in the current frame */
    uint64_t last_ns;             /* last frame it was present (active or coasting) */
    uint64_t last_meas_ns;        /* last measured frame (filter dt) */
    uint32_t frames;
    uint64_t gain_q32;            /* decay compensation: sample weight x gain */
    q16_t c_q16[AU_N_MEAS][3];    /* min, rest, max centroids */
    q16_t filt_q16[AU_N_MEAS];    /* filtered two-sided weight */
    int filt_init;
    uint32_t hw[AU_N_LEARN][AU_BINS];  /* bin weight (q10 x gain) */
    int64_t hm[AU_N_LEARN][AU_BINS];   /* bin weight x (m - lo), q16 */
};

struct au {
    struct au_settings s;
    struct pose_camera cam;
    int n_persons;
    struct au_person *p;
    uint32_t cursor;
    uint64_t inv_decay_q30;       /* 2^(1 / (half_life x 30)) */
    uint64_t prior_q10;           /* prior mass per cluster, q10 frames */
    q16_t span_floor_q16, dead_q16, fmin_q16, ffast_q16, conf_min_q16;
    q16_t yaw_max_q16, pitch_max_q16;
    uint64_t retain_ns;
    q16_t lo_q16[AU_N_LEARN], width_q16[AU_N_LEARN];
    int ch_meas[AU_N_CH], ch_sign[AU_N_CH];
};

int au_channel_source(int ch, int *sign)
{
    for (int m = 0; m < AU_N_MEAS; m++) {
        if (au_measures[m].ch_pos == ch) { *sign = 1; return m; }
        if (au_measures[m].ch_neg == ch) { *sign = -1; return m; }
    }
    return -1;
}

size_t au_arena_bytes(const struct au_settings *s)
{
    int n = s && s->max_persons > 0 && s->max_persons <= AU_MAX_PERSONS ? s->max_persons : AU_MAX_PERSONS;
    return sizeof(struct au) + 64 + (size_t)n * sizeof(struct au_person) + 64;
}

static void person_init(const struct au *au, struct au_person *p, uint32_t id, uint64_t t_ns)
{
    memset(p, 0, sizeof *p);
    p->id = id;
    p->used = 1;
    p->last_ns = t_ns;
    p->gain_q32 = GAIN_ONE;
    for (int m = 0; m < AU_N_MEAS; m++) {
        p->c_q16[m][0] = au_measures[m].p_min_q16;
        p->c_q16[m][1] = au_measures[m].p_rest_q16;
        p->c_q16[m][2] = au_measures[m].p_max_q16;
    }
    (void)au;
}

int au_open(const struct au_settings *s, const struct pose_camera *cam, struct avb_arena *a, struct au **out)
{
    if (!s || !a || !out) return -EINVAL;
    if (s->max_persons < 1 || s->max_persons > AU_MAX_PERSONS) {
        LOG_E("au", "[au] max_persons = %d: must be 1..%d", s->max_persons, AU_MAX_PERSONS);
        return -EINVAL;
    }
    if (s->refresh_budget < 0 || s->kmeans_iters < 1 || !(s->half_life_s > 0) || s->prior_frames < 0 ||
        s->span_floor < 0 || s->dead_zone < 0 || s->dead_zone >= 1 || s->near_mm <= 0 ||
        !(s->yaw_max_deg > 0) || !(s->pitch_max_deg > 0)) {
        LOG_E("au", "[au] settings out of range (refresh_budget, kmeans_iters, half_life_s, dead_zone, near_mm, yaw/pitch_max_deg)");
        return -EINVAL;
    }
    for (int m = 0; m < AU_N_MEAS; m++) {
        const struct au_measure_info *mi = &au_measures[m];
        int learn = mi->kind == AU_K_DY || mi->kind == AU_K_DX;
        if (learn != (m < AU_N_LEARN) || !(mi->p_min < mi->p_rest && mi->p_rest < mi->p_max)) {
            LOG_E("au", "au_measures.def row %s: learnt rows first, p_min < p_rest < p_max", mi->name);
            return -EINVAL;
        }
    }
    struct au *au = AVB_ARENA_NEW(a, struct au, 1, "au");
    if (!au) return -ENOMEM;
    au->p = AVB_ARENA_NEW(a, struct au_person, s->max_persons, "au persons");
    if (!au->p) return -ENOMEM;
    au->s = *s;
    if (cam) au->cam = *cam; else pose_camera_kinect(&au->cam);
    au->n_persons = s->max_persons;
    au->inv_decay_q30 = (uint64_t)llround(ldexp(pow(2.0, 1.0 / (s->half_life_s * 30.0)), 30));
    au->prior_q10 = (uint64_t)llround(s->prior_frames * 1024.0);
    au->span_floor_q16 = q16_from_double(s->span_floor);
    au->dead_q16 = q16_from_double(s->dead_zone);
    au->fmin_q16 = q16_from_double(s->filter_min_hz);
    au->ffast_q16 = q16_from_double(s->filter_fast_hz);
    au->conf_min_q16 = q16_from_double(s->conf_min);
    au->yaw_max_q16 = q16_from_double(s->yaw_max_deg * M_PI / 180.0);
    au->pitch_max_q16 = q16_from_double(s->pitch_max_deg * M_PI / 180.0);
    au->retain_ns = (uint64_t)(s->retain_s * 1e9);
    for (int m = 0; m < AU_N_LEARN; m++) {
        const struct au_measure_info *mi = &au_measures[m];
        q16_t lo = mi->p_min_q16 - (mi->p_rest_q16 - mi->p_min_q16) / 2;
        q16_t hi = mi->p_max_q16 + (mi->p_max_q16 - mi->p_rest_q16) / 2;
        au->lo_q16[m] = lo;
        au->width_q16[m] = (hi - lo + AU_BINS - 1) / AU_BINS;
    }
    for (int c = 0; c < AU_N_CH; c++) au->ch_meas[c] = au_channel_source(c, &au->ch_sign[c]);
    *out = au;
    return 0;
}

/* ---- geometry ---- */

/* Camera point of landmark i and its head-frame position (mm_q4). */
static void point_head(const struct au *au, const struct pose_result *ps, const struct lm_px_q8 *pt, int i,
                       mm_q4 cam_out[3], mm_q4 h[3])
{
    const q30_t (*R)[3] = (const q30_t (*)[3])ps->r_q30;
    int64_t P[3];
    if (ps->method == POSE_KABSCH && (ps->flags[i] & POSE_PT_DEPTH) && !(ps->flags[i] & POSE_PT_OCCLUDED)) {
        for (int k = 0; k < 3; k++) P[k] = ps->pt_mm_q4[i][k];
    } else {
        const mm_q4 *m = pose_canon68.pt_mm_q4[i];
        int64_t p0[3];
        for (int r = 0; r < 3; r++)
            p0[r] = avb_rshift_round((int64_t)R[r][0] * m[0] + (int64_t)R[r][1] * m[1] + (int64_t)R[r][2] * m[2], 30) +
                    ps->t_mm_q4[r];
        int64_t dx = avb_div_round((int64_t)(pt->x - au->cam.cx_q8) * 65536, au->cam.fx_q8);
        int64_t dy = avb_div_round((int64_t)(pt->y - au->cam.cy_q8) * 65536, au->cam.fy_q8);
        /* plane through p0 with normal n = R e_z (the head's z axis) */
        int64_t num = avb_rshift_round(R[0][2] * p0[0] + R[1][2] * p0[1] + R[2][2] * p0[2], 30);   /* mm_q4 */
        int64_t den = avb_rshift_round(R[0][2] * dx + R[1][2] * dy + (int64_t)R[2][2] * 65536, 30); /* q16 */
        int64_t z = den > 16384 ? avb_div_round(num * 65536, den) : p0[2]; /* grazing: model depth */
        P[0] = avb_rshift_round(dx * z, 16);
        P[1] = avb_rshift_round(dy * z, 16);
        P[2] = z;
    }
    for (int k = 0; k < 3; k++) cam_out[k] = avb_sat_i32(P[k]);
    int64_t d[3] = { P[0] - ps->t_mm_q4[0], P[1] - ps->t_mm_q4[1], P[2] - ps->t_mm_q4[2] };
    for (int k = 0; k < 3; k++)
        h[k] = avb_sat_i32(avb_rshift_round(R[0][k] * d[0] + R[1][k] * d[1] + R[2][k] * d[2], 30));
}

static int64_t group_mean(const mm_q4 (*h)[3], const int8_t *g, int axis)
{
    int64_t s = 0;
    int n = 0;
    for (int k = 0; k < 3; k++)
        if (g[k] >= 0) { s += h[g[k]][axis]; n++; }
    return n ? avb_div_round(s, n) : 0;
}

static int group_occluded(const struct pose_result *ps, const int8_t *g)
{
    for (int k = 0; k < 3; k++)
        if (g[k] >= 0 && (ps->flags[g[k]] & POSE_PT_OCCLUDED)) return 1;
    return 0;
}

/* q15 weight for x: max(0, 1 - (x/lim)^2) */
static q16_t falloff_q16(q16_t x, q16_t lim)
{
    q16_t r = q16_div(x, lim);
    q16_t f = Q16_ONE - q16_mul(r, r);
    return f < 0 ? 0 : f;
}

static q15_t q15_of_q16(q16_t x) { return avb_sat_i16(avb_rshift_round(x, 1)); }

/* ---- histogram and k-means ---- */

static void hist_add(const struct au *au, struct au_person *p, int m, q16_t v, q16_t w_q16)
{
    uint64_t wq10 = (uint64_t)(w_q16 >> 6);                      /* q16 -> q10 */
    uint32_t c = (uint32_t)((wq10 * p->gain_q32) >> 32);
    if (!c) return;
    int64_t off = (int64_t)v - au->lo_q16[m];
    int b = off < 0 ? 0 : (int)(off / au->width_q16[m]);
    if (b >= AU_BINS) b = AU_BINS - 1;
    p->hw[m][b] += c;
    p->hm[m][b] += (int64_t)c * off;
}

static void person_decay(const struct au *au, struct au_person *p)
{
    p->gain_q32 = (p->gain_q32 * au->inv_decay_q30) >> 30;
    if (p->gain_q32 >= GAIN_RENORM) {
        for (int m = 0; m < AU_N_LEARN; m++)
            for (int b = 0; b < AU_BINS; b++) {
                p->hw[m][b] >>= 4;
                p->hm[m][b] = p->hm[m][b] >= 0 ? p->hm[m][b] >> 4 : -((-p->hm[m][b]) >> 4);
            }
        p->gain_q32 >>= 4;
    }
}

static void kmeans_refresh(const struct au *au, struct au_person *p, int m)
{
    const struct au_measure_info *mi = &au_measures[m];
    q16_t lo = au->lo_q16[m];
    int64_t pm = (int64_t)((au->prior_q10 * p->gain_q32) >> 32);
    q16_t prior[3] = { mi->p_min_q16, mi->p_rest_q16, mi->p_max_q16 };
    q16_t *c = p->c_q16[m];
    for (int it = 0; it < au->s.kmeans_iters; it++) {
        int64_t b01 = ((int64_t)c[0] + c[1]) / 2 - lo, b12 = ((int64_t)c[1] + c[2]) / 2 - lo;
        int64_t W[3] = { 0, 0, 0 }, M[3] = { 0, 0, 0 };
        for (int b = 0; b < AU_BINS; b++) {
            int64_t w = p->hw[m][b];
            if (!w) continue;
            int64_t mm = p->hm[m][b];
            int k = mm < b01 * w ? 0 : mm < b12 * w ? 1 : 2;
            W[k] += w;
            M[k] += mm;
        }
        for (int j = 0; j < 3; j++) {
            int64_t off = (int64_t)prior[j] - lo;
            int k = off < b01 ? 0 : off < b12 ? 1 : 2;
            W[k] += pm;
            M[k] += pm * off;
        }
        for (int k = 0; k < 3; k++)
            if (W[k] > 0) c[k] = avb_sat_i32(lo + avb_div_round(M[k], W[k]));
        if (c[0] > c[1]) { q16_t t = c[0]; c[0] = c[1]; c[1] = t; }
        if (c[1] > c[2]) { q16_t t = c[1]; c[1] = c[2]; c[2] = t; }
        if (c[0] > c[1]) { q16_t t = c[0]; c[0] = c[1]; c[1] = t; }
    }
}

/* The range in use: rest, and min/max no closer to rest than span_floor x the prior's spans. */
static void range_of(const struct au *au, const struct au_person *p, int m, q16_t r[3])
{
    const struct au_measure_info *mi = &au_measures[m];
    if (m >= AU_N_LEARN) { r[0] = mi->p_min_q16; r[1] = mi->p_rest_q16; r[2] = mi->p_max_q16; return; }
    const q16_t *c = p->c_q16[m];
    q16_t up = q16_mul(au->span_floor_q16, mi->p_max_q16 - mi->p_rest_q16);
    q16_t dn = q16_mul(au->span_floor_q16, mi->p_rest_q16 - mi->p_min_q16);
    r[1] = c[1];
    r[2] = c[2] > c[1] + up ? c[2] : c[1] + up;
    r[0] = c[0] < c[1] - dn ? c[0] : c[1] - dn;
}

static q16_t two_sided(const q16_t r[3], q16_t v)
{
    q16_t d = v - r[1];
    q16_t w = d >= 0 ? q16_div(d, r[2] - r[1]) : q16_div(d, r[1] - r[0]);
    return q16_clamp(w, -Q16_ONE, Q16_ONE);
}

static q16_t dead_zone(const struct au *au, int m, q16_t y)
{
    if (m >= AU_N_LEARN) return y;
    q16_t a = y < 0 ? -y : y;
    if (a <= au->dead_q16) return 0;
    q16_t o = q16_div(a - au->dead_q16, Q16_ONE - au->dead_q16);
    return y < 0 ? -o : o;
}

/* ---- persons ---- */

static struct au_person *person_find(struct au *au, uint32_t id)
{
    for (int i = 0; i < au->n_persons; i++)
        if (au->p[i].used && au->p[i].id == id) return &au->p[i];
    return NULL;
}

static struct au_person *person_take(struct au *au, uint32_t id, uint64_t t_ns, const uint8_t *present)
{
    int best = -1;
    for (int i = 0; i < au->n_persons; i++)
        if (!au->p[i].used) { best = i; break; }
    if (best < 0)
        for (int i = 0; i < au->n_persons; i++) {
            if (present[i]) continue;
            if (best < 0 || au->p[i].last_ns < au->p[best].last_ns) best = i;
        }
    if (best < 0) return NULL;
    person_init(au, &au->p[best], id, t_ns);
    return &au->p[best];
}

int au_link(struct au *au, uint32_t new_id, uint32_t old_id)
{
    if (!au) return -EINVAL;
    struct au_person *o = person_find(au, old_id);
    if (!o) return -ENOENT;
    if (new_id == old_id) return 0;
    struct au_person *n = person_find(au, new_id);
    if (n) n->used = 0;
    o->id = new_id;
    return 0;
}

int au_forget(struct au *au, uint32_t id)
{
    struct au_person *p = au ? person_find(au, id) : NULL;
    if (!p) return -ENOENT;
    p->used = 0;
    return 0;
}

int au_known(const struct au *au, uint32_t id)
{
    for (int i = 0; au && i < au->n_persons; i++)
        if (au->p[i].used && au->p[i].id == id) return 1;
    return 0;
}

/* ---- ARKit ---- */

void au_arkit_weights(const q15_t w_q15[AU_N_CH], q15_t arkit_q15[AU_ARKIT_N])
{
    for (int k = 0; k < AU_ARKIT_N; k++) {
        int32_t s = 0;
        for (int j = 0; j < 3; j++)
            if (au_arkit[k].ch[j] >= 0) s += w_q15[au_arkit[k].ch[j]] * au_arkit[k].gain_pct[j];
        s = (int32_t)avb_div_round(s, 100);
        arkit_q15[k] = (q15_t)(s < 0 ? 0 : s > Q15_MAX ? Q15_MAX : s);
    }
}

/* ---- one frame ---- */

struct face_meas {
    int valid;
    q16_t v[AU_N_MEAS];
    q16_t w[AU_N_MEAS];  /* sample weights, q16 0..1 */
};

static void measure_face(const struct au *au, const struct au_face_in *f, struct face_meas *fm, struct au_face_out *o)
{
    const struct pose_result *ps = f->pose;
    mm_q4 h[POSE_POINTS][3];
    for (int i = 0; i < POSE_POINTS; i++) point_head(au, ps, &f->pts[i], i, o->pt_cam_mm_q4[i], h[i]);
    int64_t cl[2], cr[2];
    for (int k = 0; k < 2; k++) {
        cl[k] = ((int64_t)h[42][k] + h[45][k]) / 2;
        cr[k] = ((int64_t)h[36][k] + h[39][k]) / 2;
    }
    int64_t ex = cl[0] - cr[0], ey = cl[1] - cr[1];
    int64_t iod = avb_isqrt64((uint64_t)(ex * ex + ey * ey));    /* mm_q4 */
    static const int8_t corners[3] = { 36, 39, -1 }, corners2[3] = { 42, 45, -1 };
    int iod_occ = group_occluded(ps, corners) || group_occluded(ps, corners2);

    /* sample weight: distance x frontality (eq. 4-7 as read in docs/au.md) */
    int64_t z = ps->t_mm_q4[2];
    int64_t near = (int64_t)au->s.near_mm * 16;
    q16_t wd = Q16_ONE;
    if (z > near) {
        q16_t r = (q16_t)avb_div_round(near * 65536, z);
        wd = q16_mul(r, r);
    }
    q16_t wf = q16_mul(falloff_q16(ps->yaw_q16, au->yaw_max_q16), falloff_q16(ps->pitch_q16, au->pitch_max_q16));
    q16_t wb = q16_mul(wd, wf);
    q16_t sy = q16_sin(ps->yaw_q16);
    q16_t side_l = Q16_ONE - (sy < 0 ? -sy : 0), side_r = Q16_ONE - (sy > 0 ? sy : 0);
    o->sample_w_q15 = q15_of_q16(wb);
    fm->valid = iod > 16 * 20; /* an IOD under 20 mm is no face */
    for (int m = 0; m < AU_N_MEAS; m++) {
        const struct au_measure_info *mi = &au_measures[m];
        q16_t v = 0, w = wb;
        switch (mi->kind) {
        case AU_K_DY:
        case AU_K_DX: {
            int axis = mi->kind == AU_K_DY ? 1 : 0;
            int64_t d = group_mean(h, mi->b, axis) - group_mean(h, mi->a, axis);
            if (mi->kind == AU_K_DX && d < 0) d = -d;
            v = iod > 0 ? avb_sat_i32(avb_div_round(d * 65536, iod)) : 0;
            if (mi->side == 'L') w = q16_mul(w, side_l);
            if (mi->side == 'R') w = q16_mul(w, side_r);
            if (iod_occ || group_occluded(ps, mi->a) || group_occluded(ps, mi->b)) w = 0;
            break;
        }
        case AU_K_YAW: v = ps->yaw_q16; w = Q16_ONE; break;
        case AU_K_PITCH: v = ps->pitch_q16; w = Q16_ONE; break;
        case AU_K_ROLL: v = ps->roll_q16; w = Q16_ONE; break;
        }
        if (!fm->valid) w = 0;
        fm->v[m] = v;
        fm->w[m] = w;
        o->meas_q16[m] = v;
        o->sigma_q16[m] = w > 0 ? q16_div(SIGMA0_Q16, q16_sqrt(w)) : Q16_MAX;
    }
}

static q16_t filter_step(const struct au *au, q16_t y, q16_t x, uint64_t dt_ns)
{
    if (dt_ns < 1000000) dt_ns = 1000000;
    if (dt_ns > 200000000) dt_ns = 200000000;
    q16_t dt = (q16_t)((dt_ns * 65536 + 500000000) / 1000000000);
    q16_t e = x - y;
    q16_t fc = au->fmin_q16 + q16_mul(au->ffast_q16, q16_mul(e, e));
    q16_t r = q16_mul(q16_mul(411775 /* 2 pi */, fc), dt);
    q16_t alpha = q16_div(r, Q16_ONE + r);
    return y + q16_mul(alpha, e);
}

static void outputs(const struct au *au, const struct au_person *p, const struct face_meas *fm, struct au_face_out *o)
{
    for (int m = 0; m < AU_N_MEAS; m++) {
        range_of(au, p, m, o->range_q16[m]);
        o->two_q15[m] = q15_of_q16(dead_zone(au, m, p->filt_q16[m]));
    }
    for (int c = 0; c < AU_N_CH; c++) {
        int m = au->ch_meas[c];
        int32_t v = m < 0 ? 0 : au->ch_sign[c] * (int32_t)o->two_q15[m];
        o->w_q15[c] = (q15_t)(v < 0 ? 0 : v);
        o->conf_q15[c] = (m >= 0 && fm && fm->valid) ? q15_of_q16(fm->w[m]) : 0;
    }
    au_arkit_weights(o->w_q15, o->arkit_q15);
}

int au_frame(struct au *au, const struct au_face_in *faces, int n, uint64_t t_ns, struct au_out *out)
{
    if (!au || !out || n < 0 || n > AU_MAX_FACES || (n && !faces)) return -EINVAL;
    uint8_t present[AU_MAX_PERSONS] = { 0 };
    struct au_person *per[AU_MAX_FACES] = { 0 };
    struct face_meas fm[AU_MAX_FACES];
    out->t_ns = t_ns;
    out->n = n;
    for (int i = 0; i < au->n_persons; i++) {
        au->p[i].observed = 0;
        if (au->p[i].used && t_ns > au->p[i].last_ns && t_ns - au->p[i].last_ns > au->retain_ns) au->p[i].used = 0;
    }
    for (int k = 0; k < n; k++) {
        struct au_person *p = person_find(au, faces[k].id);
        if (p) present[p - au->p] = 1;
    }
    for (int k = 0; k < n; k++) {
        const struct au_face_in *f = &faces[k];
        struct au_face_out *o = &out->face[k];
        memset(o, 0, sizeof *o);
        o->id = f->id;
        fm[k].valid = 0;
        int meas = f->active && f->pose_ok && f->pose && f->pts;
        struct au_person *p = person_find(au, f->id);
        if (!p && meas) {
            p = person_take(au, f->id, t_ns, present);
            if (p) present[p - au->p] = 1;
        }
        per[k] = p;
        if (!p) continue;
        p->last_ns = t_ns;
        if (!meas) continue;
        measure_face(au, f, &fm[k], o);
        if (!fm[k].valid) continue;
        p->observed = 1;
        p->frames++;
        person_decay(au, p);
        for (int m = 0; m < AU_N_LEARN; m++)
            if (fm[k].w[m] >= au->conf_min_q16) hist_add(au, p, m, fm[k].v[m], fm[k].w[m]);
    }
    /* budgeted k-means refreshes, round robin over (person slot, measurement) */
    uint32_t total = (uint32_t)au->n_persons * AU_N_LEARN;
    int done = 0;
    for (uint32_t tries = 0; tries < total && done < au->s.refresh_budget; tries++) {
        uint32_t idx = au->cursor++ % total;
        if (au->cursor >= total) au->cursor = 0;
        struct au_person *p = &au->p[idx / AU_N_LEARN];
        if (!p->used || !p->observed) continue;
        kmeans_refresh(au, p, (int)(idx % AU_N_LEARN));
        done++;
    }
    for (int k = 0; k < n; k++) {
        struct au_person *p = per[k];
        struct au_face_out *o = &out->face[k];
        if (!p) continue;
        if (fm[k].valid) {
            uint64_t dt = p->filt_init ? t_ns - p->last_meas_ns : 0;
            for (int m = 0; m < AU_N_MEAS; m++) {
                q16_t r[3];
                range_of(au, p, m, r);
                q16_t x = two_sided(r, fm[k].v[m]);
                if (!p->filt_init) p->filt_q16[m] = x;
                else if (fm[k].w[m] >= au->conf_min_q16) p->filt_q16[m] = filter_step(au, p->filt_q16[m], x, dt);
            }
            p->filt_init = 1;
            p->last_meas_ns = t_ns;
            o->valid = 1;
        }
        o->frames = p->frames;
        outputs(au, p, fm[k].valid ? &fm[k] : NULL, o);
    }
    return 0;
}
