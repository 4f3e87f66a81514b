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
/* The measured noise of a row (docs/au.md 4): the running mean of rho = |m - m_last| / sigma_lm
 * (sigma_lm the model's landmark-noise sigma of the sample), each frame moved by 1/32 of (rho -
 * est) clipped to +-est. White noise at the model's sigma settles at 1.04 (the clipped mean of a
 * half-normal of scale sqrt 2), so est / 1.04 is the measured share of the model's noise. Q16:
 * 1.04 -> 68140; a row constant to 1e-4 IOD against a 0.005 sigma (rho 0.02) halves est in 22
 * frames, an onset frame (rho 10) raises it by 1/32 of itself. */
#define AU_NOISE_EQ_Q16 68140
/* the filter sizes its band for 1.15 x the measured noise (q16 1.04 / 1.15 -> 59252
 * is the estimate that reads as the model's noise) */
#define AU_NOISE_FULL_Q16 59252
#define AU_NOISE_RATE_SHIFT 5
#define GAIN_RENORM ((uint64_t)1 << 36)   /* at 16x the bins are shifted down by 4 bits */

struct au_person {
    uint32_t id;
    int used;
    int observed;                 /* measured in the current frame */
    uint64_t last_ns;             /* last frame it was present (active or coasting) */
    uint64_t last_meas_ns;        /* last measured frame (filter dt) */
    uint32_t frames;
    uint64_t gain_q32;            /* decay compensation: sample weight x gain */
    int32_t c_q24[AU_N_MEAS][3];  /* min, rest, max centroids, Q24 (range_step moves them by fractions of a q16 step) */
    q16_t filt_q16[AU_N_MEAS];    /* filtered two-sided weight */
    q16_t trend_q16[AU_N_MEAS];   /* the filter's innovation x - y, low-passed at trend_hz (weight units) */
    q16_t base_q16[AU_N_MEAS];    /* the same filter without the fast follow: what the learning gate reads */
    q16_t sigw_q16[AU_N_MEAS];    /* the last sample's uncertainty in weight units */
    q16_t open_q16[AU_N_MEAS];    /* 0..1: the share of the dead zone an onset has opened (kept while the weight reads beyond
                                   * half the zone); q16: 1 -> 65536, half open 32768 */
    int32_t sig_q24[AU_N_MEAS];   /* the last sample's uncertainty, measurement units, Q24 */
    int filt_init;
    q16_t yaw_last_q16;           /* the yaw row's last two-sided value (head_turning), weight units q16 */
    q16_t gate_q16[AU_N_MEAS];    /* 1: the rest sits at the histogram's mode, the learning gate applies */
    q16_t noise_q16[AU_N_LEARN];  /* measured noise: running robust mean of |frame-to-frame change| / the model's sigma, q16
                                   * (white noise at the model's sigma settles at AU_NOISE_EQ = 1.04 -> 68140) */
    int32_t last_v_q24[AU_N_LEARN]; /* the row's last measurement that moved the filter (IOD, Q24) */
    uint8_t last_ok[AU_N_LEARN];  /* last_v_q24 holds a measurement */
    uint32_t hw[AU_N_LEARN][AU_BINS];  /* bin weight (q12 x gain) */
    int64_t hm[AU_N_LEARN][AU_BINS];   /* bin weight x (m - lo), Q24 (below 2^61: at most 2^28.3 of weight in a row x a saturated Q24 offset, 2^32) */
};

struct au {
    struct au_settings s;
    struct pose_camera cam;
    int n_persons;
    struct au_person *p;
    uint32_t cursor;
    uint64_t inv_decay_q30;       /* 2^(1 / (half_life x 30)) */
    uint64_t prior_q12;           /* prior mass of the min and max clusters, q12 frames */
    uint64_t prior_rest_q12;      /* prior mass of the rest cluster */
    uint32_t learn_gate_frames;   /* expressive samples are down-weighted after this many frames */
#define AU_Q16(setting, field, scale, unit) q16_t field;
#include "au/au_q16.def"   /* the settings in Q16, set at open */
#undef AU_Q16
    q16_t g_q16[AU_N_MEAS];       /* sqrt(1/|A| + 1/|B|): noise gain of a row's two group means */
    uint64_t retain_ns;
    q16_t lo_q16[AU_N_LEARN], width_q16[AU_N_LEARN];
    /* the table's population values in Q24, from its doubles (their q16 forms are up to 7.6e-6 IOD
     * off, a constant bias between this path and the double one where they anchor a centroid):
     * min / rest / max, the excursions from rest (p_min - p_rest, p_max - p_rest) and the span
     * floors (span_floor x the excursions). 0.0419 -> 702965 (lid_outer rest, Q24). */
    int32_t pop_q24[AU_N_LEARN][3], exc_q24[AU_N_LEARN][2], floor_q24[AU_N_LEARN][2];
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
        for (int j = 0; j < 3; j++)
            p->c_q24[m][j] = m < AU_N_LEARN ? au->pop_q24[m][j] : (j == 0 ? au_measures[m].p_min_q16 : j == 1 ? au_measures[m].p_rest_q16 : au_measures[m].p_max_q16) * 256;
        p->gate_q16[m] = Q16_ONE;
    }
    for (int m = 0; m < AU_N_LEARN; m++) p->noise_q16[m] = AU_NOISE_EQ_Q16;
}

int au_open(const struct au_settings *s, const struct pose_camera *cam, struct avb_arena *a, struct au **out)
{
    if (!s || !a || !out) return -EINVAL;
    if (s->max_persons < 1 || s->max_persons > AU_MAX_PERSONS) {
        LOG_E("au", "[au] max_persons = %d: must be 1..%d", s->max_persons, AU_MAX_PERSONS);
        return -EINVAL;
    }
#define AU_CHECK(cond, field)                                                   \
    do {                                                                        \
        if (!(cond)) {                                                          \
            LOG_E("au", "[au] %s out of range (%s)", field, #cond);              \
            return -EINVAL;                                                     \
        }                                                                       \
    } while (0)
    AU_CHECK(s->refresh_budget >= 0, "refresh_budget");
    AU_CHECK(s->kmeans_iters >= 1, "kmeans_iters");
    AU_CHECK(s->half_life_s > 0, "half_life_s");
    AU_CHECK(s->prior_frames >= 0, "prior_frames");
    AU_CHECK(s->prior_rest_frames >= 0, "prior_rest_frames");
    AU_CHECK(s->span_floor > 0, "span_floor");
    AU_CHECK(s->dead_zone >= 0 && s->dead_zone < 1, "dead_zone");
    AU_CHECK(s->near_mm > 0, "near_mm");
    AU_CHECK(s->yaw_max_deg > 0, "yaw_max_deg");
    AU_CHECK(s->pitch_max_deg > 0, "pitch_max_deg");
    AU_CHECK(s->landmark_noise_px > 0, "landmark_noise_px");
    AU_CHECK(s->expressive_weight >= 0 && s->expressive_weight <= 1, "expressive_weight");
    AU_CHECK(s->range_step > 0 && s->range_step <= 1, "range_step");
    AU_CHECK(s->hold_yaw_deg > 0, "hold_yaw_deg");
    AU_CHECK(s->hold_pitch_deg > 0, "hold_pitch_deg");
    AU_CHECK(s->trend_hz > 0, "trend_hz");
    AU_CHECK(s->follow_hz >= 0, "follow_hz");
    AU_CHECK(s->follow_yaw_deg > 0, "follow_yaw_deg");
    AU_CHECK(s->sym_yaw_deg > 0, "sym_yaw_deg");
    AU_CHECK(s->noise_floor > 0 && s->noise_floor <= 1, "noise_floor");
    AU_CHECK(s->move_sigma >= 0, "move_sigma");
#undef AU_CHECK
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
    au->prior_q12 = (uint64_t)llround(s->prior_frames * 4096.0);
    au->prior_rest_q12 = (uint64_t)llround(s->prior_rest_frames * 4096.0);
    au->learn_gate_frames = (uint32_t)llround(s->learn_gate_s * 30.0);
#define AU_Q16(setting, field, scale, unit) au->field = q16_from_double(s->setting * (scale));
#include "au/au_q16.def"
#undef AU_Q16
    au->retain_ns = (uint64_t)(s->retain_s * 1e9);
    for (int m = 0; m < AU_N_MEAS; m++) {
        int na = 0, nb = 0;
        for (int k = 0; k < 3; k++) { na += au_measures[m].a[k] >= 0; nb += au_measures[m].b[k] >= 0; }
        au->g_q16[m] = na && nb ? q16_from_double(sqrt(1.0 / na + 1.0 / nb)) : 0;
    }
    for (int m = 0; m < AU_N_LEARN; m++) {
        const struct au_measure_info *mi = &au_measures[m];
        q16_t lo = mi->p_min_q16 - (mi->p_max_q16 - mi->p_min_q16);   /* a person may sit a whole span off */
        q16_t hi = mi->p_max_q16 + (mi->p_max_q16 - mi->p_min_q16);
        au->lo_q16[m] = lo;
        au->width_q16[m] = (hi - lo + AU_BINS - 1) / AU_BINS;
        double pv[3] = { mi->p_min, mi->p_rest, mi->p_max };
        for (int j = 0; j < 3; j++) au->pop_q24[m][j] = (int32_t)llround(ldexp(pv[j], 24));
        au->exc_q24[m][0] = (int32_t)llround(ldexp(mi->p_min - mi->p_rest, 24));
        au->exc_q24[m][1] = (int32_t)llround(ldexp(mi->p_max - mi->p_rest, 24));
        au->floor_q24[m][0] = (int32_t)llround(ldexp(s->span_floor * (mi->p_rest - mi->p_min), 24));
        au->floor_q24[m][1] = (int32_t)llround(ldexp(s->span_floor * (mi->p_max - mi->p_rest), 24));
    }
    for (int c = 0; c < AU_N_CH; c++) au->ch_meas[c] = au_channel_source(c, &au->ch_sign[c]);
    *out = au;
    return 0;
}

/* ---- geometry ---- */

/* Camera point of landmark i (mm_q4, for the CSV: the lifted point when there is one) and its
 * head-frame position in mm Q12, from the ray cut with the face plane (with point_depth: from the
 * lifted point; docs/au.md section 2). At
 * mm_q4 the rounding (1/16 mm) would be 5 % of a 1.2 mm lid span. The ray (x/z, y/z) is Q30
 * (Q16 would put 0.015 mm of rounding on a point 1 m away, 2.4e-4 IOD: a tenth of a weight step
 * on the lower-lid rows). Products stay below 2^62: |R| <= 2^30, |ray| < 2^30 (+-45 degrees of
 * field), head-frame points below 2^24 (4 m in Q12). */
static void point_head(const struct au *au, const struct pose_result *ps, const struct lm_px_q8 *pt, int i,
                       mm_q4 cam_out[3], int32_t h_q12[3])
{
    const q30_t (*R)[3] = (const q30_t (*)[3])ps->r_q30;
    int64_t P[3], t[3];
    for (int k = 0; k < 3; k++) t[k] = (int64_t)ps->t_mm_q4[k] * 256;
    int64_t dx = avb_div_round((int64_t)(pt->x - au->cam.cx_q8) * ((int64_t)1 << 30), au->cam.fx_q8);   /* ray, Q30 */
    int64_t dy = avb_div_round((int64_t)(pt->y - au->cam.cy_q8) * ((int64_t)1 << 30), au->cam.fy_q8);
    int64_t z, zl = 0;
    int lifted = ps->method == POSE_KABSCH && (ps->flags[i] & POSE_PT_DEPTH) && !(ps->flags[i] & POSE_PT_OCCLUDED);
    if (lifted) zl = (int64_t)ps->pt_mm_q4[i][2] * 256;   /* the lifted point's depth, mm Q12 */
    if (lifted && au->s.point_depth) {
        z = zl;
    } else {
        const mm_q4 *m = pose_canon68.pt_mm_q4[i];
        int64_t p0[3];
        for (int r = 0; r < 3; r++)
            p0[r] = avb_rshift_round((int64_t)R[r][0] * m[0] + (int64_t)R[r][1] * m[1] + (int64_t)R[r][2] * m[2], 22) + t[r];
        /* plane through p0 with normal n = R e_z (the head's z axis) */
        int64_t num = avb_rshift_round(R[0][2] * p0[0] + R[1][2] * p0[1] + R[2][2] * p0[2], 30);   /* mm Q12 */
        int64_t den = avb_rshift_round(R[0][2] * dx + R[1][2] * dy + ((int64_t)R[2][2] << 30), 30); /* Q30 */
        z = den > ((int64_t)1 << 28) ? avb_div_round(num * ((int64_t)1 << 30), den) : p0[2]; /* grazing: model depth */
    }
    P[0] = avb_rshift_round(dx * z, 30);
    P[1] = avb_rshift_round(dy * z, 30);
    P[2] = z;
    if (lifted) {   /* the output keeps the lifted point */
        cam_out[0] = avb_sat_i32(avb_rshift_round(avb_rshift_round(dx * zl, 30), 8));
        cam_out[1] = avb_sat_i32(avb_rshift_round(avb_rshift_round(dy * zl, 30), 8));
        cam_out[2] = avb_sat_i32(avb_rshift_round(zl, 8));
    } else {
        for (int k = 0; k < 3; k++) cam_out[k] = avb_sat_i32(avb_rshift_round(P[k], 8));
    }
    int64_t d[3] = { P[0] - t[0], P[1] - t[1], P[2] - t[2] };
    for (int k = 0; k < 3; k++)
        h_q12[k] = avb_sat_i32(avb_rshift_round(R[0][k] * d[0] + R[1][k] * d[1] + R[2][k] * d[2], 30));
}

static int64_t group_mean(const int32_t (*h)[3], const int8_t *g, int axis)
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
        if (g[k] >= 0 && (ps->flags[g[k]] & (POSE_PT_OCCLUDED | POSE_PT_DAMAGED))) return 1;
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

/* Bin position of an offset from lo (Q24): the bin below it and the share (q16) of the one above,
 * bin centres at lo + (b + 1/2) width, clamped to the first and last bin. */
static int bin_split(const struct au *au, int m, int64_t off_q24, int64_t *frac)
{
    int64_t u = avb_div_round(off_q24 * 65536, (int64_t)au->width_q16[m] * 256) - 32768;
    int64_t b = u >> 16;   /* floor */
    *frac = u & 0xffff;
    if (b < 0) { *frac = 0; return 0; }
    if (b >= AU_BINS - 1) { *frac = 0; return AU_BINS - 1; }
    return (int)b;
}

#define Q24_ONE ((int64_t)1 << 24)
/* x f / 2^16 rounded, for |x| up to 2^62 and f in 0..2^16 (the product would overflow) */
static int64_t mul_q16_frac(int64_t x, int64_t f)
{
    return (x >> 16) * f + (((x & 0xffff) * f + 32768) >> 16);
}

/* smoothstep t^2 (3 - 2t) of t in 0..1, Q24 */
static int64_t smooth_q24(int64_t t)
{
    return avb_rshift_round(avb_rshift_round(t * t, 24) * (3 * Q24_ONE - 2 * t), 24);
}

/* The sample goes to the two bins around it, shared linearly by its distance to their centres,
 * with its exact value in their first moments: the histogram is continuous in v (a sample on a
 * bin edge does not land in a different bin for a rounding difference). */
static void hist_add(const struct au *au, struct au_person *p, int m, int32_t v_q24, q16_t w_q16)
{
    uint64_t w = (uint64_t)(w_q16 < 0 ? 0 : w_q16);                           /* q16 */
    uint32_t c = (uint32_t)((w * p->gain_q32 + ((uint64_t)1 << 35)) >> 36);   /* q12 x gain: q16 x q32 >> 36 */
    if (!c) return;
    int64_t off = (int64_t)v_q24 - (int64_t)au->lo_q16[m] * 256, frac;        /* Q24 */
    int b = bin_split(au, m, off, &frac);
    uint32_t c1 = (uint32_t)(((uint64_t)c * (uint64_t)frac + 32768) >> 16), c0 = c - c1;
    p->hw[m][b] += c0;
    p->hm[m][b] += (int64_t)c0 * off;
    if (c1) {
        p->hw[m][b + 1] += c1;
        p->hm[m][b + 1] += (int64_t)c1 * off;
    }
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

/* Weighted 1-D k-means with 3 clusters (min / rest / max) over the histogram plus the population
 * priors. Seed: the rest moves towards the histogram's mode (the heaviest 5-bin window: people
 * rest more than they express). Then kmeans_iters Lloyd steps in which the rest cluster's
 * boundaries are rest -/+ min(half the floor spans, 3 sigma) instead of the midpoints to the
 * other centroids (with midpoints a frequent expression pulls the rest centroid into itself). The
 * priors are relative to the person's rest: anchors of mass prior_frames at rest + (p_min -
 * p_rest) and rest + (p_max - p_rest) (a face whose rest sits far from the population's keeps
 * the population's excursions), and prior_rest_frames at the seeded rest itself (the rest cluster
 * never empties). */
static void kmeans_refresh(const struct au *au, struct au_person *p, int m)
{
    const struct au_measure_info *mi = &au_measures[m];
    /* Q24 throughout (offsets from lo): a q16 centroid, bin mean or boundary is 7.6e-6 IOD off,
     * and an expressive person's rest walk (a mean shift between two modes) carries such a
     * difference on and grows it */
    int64_t lo = (int64_t)au->lo_q16[m] * 256, tw = (int64_t)au->width_q16[m] * 256;
    int64_t pm = (int64_t)((au->prior_q12 * p->gain_q32 + (1u << 31)) >> 32);
    int64_t pr = (int64_t)((au->prior_rest_q12 * p->gain_q32 + (1u << 31)) >> 32);
    int32_t *cp = p->c_q24[m];
    int64_t c[3];
    for (int j = 0; j < 3; j++) c[j] = cp[j];
    const uint32_t *hw = p->hw[m];
    const int64_t *hm = p->hm[m];
    int64_t S[AU_BINS], best = 0;           /* 5-bin window masses */
    for (int b = 0; b < AU_BINS; b++) {
        int64_t sum = 0;
        for (int j = b - 2; j <= b + 2; j++)
            if (j >= 0 && j < AU_BINS) sum += hw[j];
        S[b] = sum;
        if (sum > best) best = sum;
    }
    if (best > 0) {
        /* the window around the current rest, interpolated between the two bins around it */
        int64_t fr;
        int cb = bin_split(au, m, c[1] - lo, &fr);
        int64_t cur = S[cb] + (cb + 1 < AU_BINS ? avb_rshift_round((S[cb + 1] - S[cb]) * fr, 16) : 0);
        /* the mode, continuous in the data: a soft argmax, each window's centroid weighted by
         * (mass / heaviest)^16; a row whose expressions go one way only rests at the other end
         * of its distribution: from that end, the first window holding about half the heaviest's
         * mass (a ramp from 0.4 to 0.6 of it, each window taking what the ones before left) */
        int one_way = (mi->ch_pos >= 0) != (mi->ch_neg >= 0);
        int64_t A = 0, AC = 0, AS = 0, rem = 65536;
        for (int k = 0; k < AU_BINS && rem > 0; k++) {
            int b = one_way && mi->ch_neg >= 0 ? AU_BINS - 1 - k : k;
            /* windows lighter than 0.4 (one way: no share) or 0.5 (two ways: 0.5^16 = 1 / 65536)
             * of the heaviest take nothing: skipped before the division */
            if (S[b] <= 0 || (one_way ? S[b] * 5 < best * 2 : S[b] * 2 < best)) continue;
            int64_t q = avb_div_round(S[b] * 65536, best), a;
            if (one_way) {
                int64_t g = avb_div_round((q - 26214) * 65536, 13107);
                g = g < 0 ? 0 : g > 65536 ? 65536 : g;
                a = avb_rshift_round(rem * g, 16);
                rem -= a;
            } else {
                a = q;
                for (int e = 0; e < 4; e++) a = avb_rshift_round(a * a, 16);
            }
            if (!a) continue;
            int64_t W = 0, M = 0;
            for (int j = b - 2; j <= b + 2; j++)
                if (j >= 0 && j < AU_BINS) { W += hw[j]; M += hm[j]; }
            A += a;
            AC += a * avb_div_round(M, W);   /* the window's mean, Q24 */
            AS += avb_rshift_round(a * S[b], 16);
        }
        int64_t target = one_way && A > 0 ? avb_div_round(AS * 65536, A) : best;
        /* the rest moves towards the mode by a share that grows smoothly with how much heavier
         * that window is than the one around the current rest: 0 up to 1.25x, all of the way
         * from 2x (1.5x and 3x once the person is known, learn_gate_s): a rest captured by an
         * early expression is recovered, near-equal modes do not make it hop. Ratio and shares
         * in Q24 (a q16 ratio of 1.5 is 1e-5 off, times the 2 / ratio slope of the share and a
         * 0.05 IOD hop: 1.5e-6 IOD) */
        int young = p->frames <= au->learn_gate_frames;
        int64_t r0 = young ? 20971520 : 25165824, r1 = young ? 33554432 : 50331648; /* ratio Q24: 1.25/2, 1.5/3 */
        int64_t ratio = cur > 0 ? avb_div_round(target * 16777216, cur) : r1;
        /* the learning gate protects a rest at the mode only: one captured by an expression
         * (a heavier window elsewhere) takes the returning neutral samples at full weight */
        int64_t tg = ratio <= Q24_ONE ? 0 : ratio >= r0 ? Q24_ONE : avb_div_round((ratio - Q24_ONE) * Q24_ONE, r0 - Q24_ONE);
        p->gate_q16[m] = (q16_t)(65536 - avb_rshift_round(smooth_q24(tg), 8));
        if (ratio > r0 && A > 0) {
            int64_t t = ratio >= r1 ? Q24_ONE : avb_div_round((ratio - r0) * Q24_ONE, r1 - r0);
            int64_t mode = lo + avb_div_round(AC, A);
            c[1] += avb_rshift_round((mode - c[1]) * smooth_q24(t), 24);
        }
    }
    int64_t prior[3] = { c[1] + au->exc_q24[m][0], c[1], c[1] + au->exc_q24[m][1] };
    /* the rest cluster spans rest -/+ min(half the floor span, 3 sigma of the last sample), at
     * least one bin: wide spans (the lip gap's 15 mm) would otherwise take in the onsets */
    int64_t hdn = au->floor_q24[m][0] / 2, hup = au->floor_q24[m][1] / 2;
    int64_t h3 = 3 * (int64_t)p->sig_q24[m];
    if (h3 < tw) h3 = tw;
    if (hdn > h3) hdn = h3;
    if (hup > h3) hup = h3;
    for (int it = 0; it < au->s.kmeans_iters; it++) {
        int64_t bl = c[1] - hdn - lo, bu = c[1] + hup - lo;
        int64_t Wk[3] = { 0, 0, 0 }, Mk[3] = { 0, 0, 0 };
        /* a bin whose mean lies within half a bin width of a boundary is shared linearly
         * between the two clusters: the centroids are continuous in the data */
        for (int b = 0; b < AU_BINS; b++) {
            int64_t w = hw[b];
            if (!w) continue;
            int64_t v = avb_div_round(hm[b], w);   /* the bin's mean, Q24 */
            int64_t f0 = avb_div_round((bl - v) * 65536, tw) + 32768;
            int64_t f2 = avb_div_round((v - bu) * 65536, tw) + 32768;
            f0 = f0 < 0 ? 0 : f0 > 65536 ? 65536 : f0;
            f2 = f2 < 0 ? 0 : f2 > 65536 ? 65536 : f2;
            int64_t f[3] = { f0, 65536 - f0 - f2, f2 };
            for (int k = 0; k < 3; k++) {
                if (!f[k]) continue;
                Wk[k] += avb_rshift_round(w * f[k], 16);
                Mk[k] += mul_q16_frac(hm[b], f[k]);
            }
        }
        for (int j = 0; j < 3; j++) {
            int64_t mass = j == 1 ? pr : pm;
            Wk[j] += mass;
            Mk[j] += mass * (prior[j] - lo);
        }
        for (int k = 0; k < 3; k++)
            if (Wk[k] > 0) c[k] = lo + avb_div_round(Mk[k], Wk[k]);
    }
    if (c[0] > c[1]) c[0] = c[1];
    if (c[2] < c[1]) c[2] = c[1];
    /* a known person's centroids take range_step of the move (a new face's all of it) */
    q16_t k = p->frames <= au->learn_gate_frames ? Q16_ONE : au->range_step_q16;
    for (int j = 0; j < 3; j++) cp[j] = avb_sat_i32(cp[j] + avb_rshift_round((c[j] - cp[j]) * k, 16));
}

/* The range in use: rest, and min/max no closer to rest than span_floor x the prior's spans;
 * Q24 (the centroids' own format: the weights read it unrounded). */
static void range_of24(const struct au *au, const struct au_person *p, int m, int64_t r[3])
{
    const struct au_measure_info *mi = &au_measures[m];
    if (m >= AU_N_LEARN) { r[0] = (int64_t)mi->p_min_q16 * 256; r[1] = (int64_t)mi->p_rest_q16 * 256; r[2] = (int64_t)mi->p_max_q16 * 256; return; }
    const int32_t *c = p->c_q24[m];
    int64_t up = (int64_t)c[1] + au->floor_q24[m][1], dn = (int64_t)c[1] - au->floor_q24[m][0];
    r[1] = c[1];
    r[2] = c[2] > up ? c[2] : up;
    r[0] = c[0] < dn ? c[0] : dn;
}

/* the same in q16, for the output */
static void range_of(const struct au *au, const struct au_person *p, int m, q16_t r[3])
{
    int64_t r24[3];
    range_of24(au, p, m, r24);
    for (int j = 0; j < 3; j++) r[j] = avb_sat_i32(avb_rshift_round(r24[j], 8));
}

/* two-sided weight of v (Q24) in the range r (Q24), q16 */
static q16_t two_sided(const int64_t r[3], int64_t v)
{
    int64_t d = v - r[1], s = d >= 0 ? r[2] - r[1] : r[1] - r[0];
    if (s <= 0) return d > 0 ? Q16_ONE : d < 0 ? -Q16_ONE : 0;
    int64_t w = avb_div_round(d * 65536, s);
    return (q16_t)(w < -Q16_ONE ? -Q16_ONE : w > Q16_ONE ? Q16_ONE : w);
}

/* The dead zone's width: dead_zone + noise_dead_zone x sigma_w (the noise of the filtered weight
 * grows with the sample's), at most 0.9 (q16). */
static q16_t dead_width(const struct au *au, q16_t sigw)
{
    q16_t dz = q16_add(au->dead_q16, q16_mul(au->noise_dz_q16, sigw));
    return dz > 58982 ? 58982 : dz;
}

/* Dead zone near rest: dead_width less the share onset_open x open (q16) an onset has opened;
 * the rest is rescaled so 1 stays 1. */
static q16_t dead_zone(const struct au *au, int m, q16_t y, q16_t sigw, q16_t open)
{
    if (m >= AU_N_LEARN) return y;
    q16_t dz = dead_width(au, sigw);
    dz = q16_mul(dz, Q16_ONE - q16_mul(au->onset_open_q16, open));
    q16_t a = y < 0 ? -y : y;
    if (a <= dz) return 0;
    q16_t o = q16_div(a - dz, Q16_ONE - dz);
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
    int32_t v_q24[AU_N_MEAS];  /* the same in Q24 (what the histogram and the weights read; q16 for the output) */
    q16_t w[AU_N_MEAS];    /* sample weights, q16 0..1 */
    int32_t sig_q24[AU_N_MEAS]; /* uncertainty, measurement units, Q24 (a 0.005 IOD sigma is 328 in Q16: 0.15 % steps) */
    int32_t lm_sig_q24[AU_N_MEAS]; /* its landmark-noise part alone (before the head-turn term), Q24 */
    int32_t lm0_sig_q24[AU_N_MEAS]; /* the same before the frontality factor 1 / sqrt(fs): what the noise estimate compares with, Q24 */
    int64_t turn2_q48;           /* the head-turn term squared, Q48 */
    q16_t follow_q16[AU_N_MEAS]; /* share of the filter's step a learnt row takes: 1 frontal, 0 turned (held) */
    q16_t fast_q16;              /* share of the fast follow this frame: 1 near-frontal, 0 turned (follow_yaw_deg) */
    q16_t sym_q16;               /* own share of a paired row's weight: 1 near-frontal, 0 turned (sym_yaw_deg) */
};

/* The head frame for the measurements, with depth: the rigid fit of the lifted points that no
 * expression moves (eye corners, nose bridge, nose wings and base) to the canonical model. The
 * pose stage fits all 68 points and refines on the 2D reprojection; on a turned head the contour
 * points (lifted off the silhouette) and the landmark model's lean to the frontal shape make it
 * under-read the turn (about 20 of 30 degrees on the default scene), which rotates the lower face
 * by the difference in the head frame: the mouth corners, 10..25 mm behind the nose, move
 * sideways by 3..5 mm. Without depth, or with fewer than 6 of these points lifted, the pose's. */
static const int8_t au_rigid_pts[] = { 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 39, 42, 45 };
#define AU_N_RIGID ((int)sizeof au_rigid_pts)

static void head_frame(const struct pose_result *ps, struct pose_result *hf)
{
    *hf = *ps;
    if (ps->method != POSE_KABSCH) return;
    mm_q4 model[AU_N_RIGID][3], meas[AU_N_RIGID][3];
    q15_t w[AU_N_RIGID];
    int n = 0;
    for (int k = 0; k < AU_N_RIGID; k++) {
        int i = au_rigid_pts[k];
        int ok = (ps->flags[i] & POSE_PT_DEPTH) && !(ps->flags[i] & (POSE_PT_OCCLUDED | POSE_PT_DAMAGED));
        for (int j = 0; j < 3; j++) { model[k][j] = pose_canon68.pt_mm_q4[i][j]; meas[k][j] = ps->pt_mm_q4[i][j]; }
        w[k] = ok ? Q15_MAX : 0;
        n += ok;
    }
    if (n < 6) return;
    if (pose_kabsch((const mm_q4 (*)[3])model, (const mm_q4 (*)[3])meas, w, AU_N_RIGID, hf->r_q30, hf->t_mm_q4, NULL) != 0) *hf = *ps;
    else pose_euler(hf->r_q30, &hf->yaw_q16, &hf->pitch_q16, &hf->roll_q16); /* weights, sigma, head angles */
}

/* The share of the model's landmark sigma the weight filter uses for row m: the measured noise of
 * the frames before (est / 1.04, AU_NOISE_EQ_Q16) clamped to noise_floor..1; then this frame's
 * rho updates est (never below noise_floor x 1.04, so a row that turns noisy is followed within
 * ln(1/floor) x 32 frames). Continuous in v: the clip is a clamp, not a decision. */
static q16_t noise_share(const struct au *au, struct au_person *p, int m, int32_t v_q24, int32_t lm_sig_q24)
{
    q16_t est = p->noise_q16[m];
    q16_t sh = q16_clamp(q16_div(est, AU_NOISE_FULL_Q16), au->noise_floor_q16, Q16_ONE);
    if (p->last_ok[m] && lm_sig_q24 > 0) {
        int64_t dv = (int64_t)v_q24 - p->last_v_q24[m];
        if (dv < 0) dv = -dv;
        int64_t rho = (dv << 16) / lm_sig_q24;   /* q16: dv Q24 x 2^16 / sigma Q24 */
        if (rho > 16 * (int64_t)Q16_ONE) rho = 16 * (int64_t)Q16_ONE;
        int64_t d = rho - est;
        if (d > est) d = est;
        if (d < -est) d = -est;
        int64_t ne = est + avb_rshift_round(d, AU_NOISE_RATE_SHIFT);
        int64_t lo = avb_rshift_round((int64_t)au->noise_floor_q16 * AU_NOISE_EQ_Q16, 16);
        p->noise_q16[m] = (q16_t)(ne < lo ? lo : ne);
    }
    p->last_v_q24[m] = v_q24;
    p->last_ok[m] = 1;
    return sh;
}

/* smoothstep of t over 0..1 (q16, clamped) */
static q16_t smooth01(q16_t t)
{
    t = q16_clamp(t, 0, Q16_ONE);
    return q16_mul(q16_mul(t, t), 3 * Q16_ONE - 2 * t);
}

/* 1 up to |a| = a0, 0 from 2 a0, smoothstep between (q16) */
static q16_t hold_ramp_q16(q16_t a, q16_t a0)
{
    if (a < 0) a = -a;
    return Q16_ONE - smooth01(q16_div(a - a0, a0));
}

static void measure_face(const struct au *au, const struct au_face_in *f, struct face_meas *fm, struct au_face_out *o)
{
    struct pose_result hf;
    head_frame(f->pose, &hf);
    const struct pose_result *ps = &hf;
    int32_t h[POSE_POINTS][3];
    const struct lm_px_q8 *pts = f->pts_raw ? f->pts_raw : f->pts;
    for (int i = 0; i < POSE_POINTS; i++) point_head(au, ps, &pts[i], i, o->pt_cam_mm_q4[i], h[i]);
    /* eye centres from the corners, doubled (no rounding) */
    int64_t ex = ((int64_t)h[42][0] + h[45][0]) - ((int64_t)h[36][0] + h[39][0]);
    int64_t ey = ((int64_t)h[42][1] + h[45][1]) - ((int64_t)h[36][1] + h[39][1]);
    int64_t iod2 = avb_isqrt64((uint64_t)(ex * ex + ey * ey));   /* 2 x IOD, mm Q12 */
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
    int damaged = 0;   /* points on image rows lost in transfer: the frame counts for less */
    for (int i = 0; i < POSE_POINTS; i++) damaged += (ps->flags[i] & POSE_PT_DAMAGED) != 0;
    if (damaged) wb = (q16_t)((int64_t)wb * (POSE_POINTS - damaged) / POSE_POINTS);
    q16_t sy = q16_sin(ps->yaw_q16);
    q16_t side_l = Q16_ONE - (sy < 0 ? -sy : 0), side_r = Q16_ONE - (sy > 0 ? sy : 0);
    o->sample_w_q15 = q15_of_q16(wb);
    q16_t hold = q16_mul(hold_ramp_q16(ps->pitch_q16, au->hold_pitch_q16), hold_ramp_q16(ps->yaw_q16, au->hold_yaw_q16));
    fm->fast_q16 = hold_ramp_q16(ps->yaw_q16, au->follow_yaw_q16);
    fm->sym_q16 = hold_ramp_q16(ps->yaw_q16, au->sym_yaw_q16);
    fm->valid = iod2 > 2 * 4096 * 20 && z > 0; /* an IOD under 20 mm is no face */
    /* landmark noise in IOD units at this distance: sigma_px x (z / fx) / IOD */
    q16_t mmpp = avb_sat_i32(avb_div_round(z * 16 * 65536, au->cam.fx_q8));
    /* in Q24 (Q16 rounding of a ~0.005 IOD sigma is 0.3 %, and the square root floors) */
    int64_t base_q24 = fm->valid ? avb_div_round((int64_t)au->noise_px_q16 * mmpp * 32, iod2) : 0;
    q16_t sp = q16_sin(ps->pitch_q16);
    int64_t turn_q24 = avb_rshift_round((int64_t)au->turn_sig_q16 * (avb_rshift_round((int64_t)sy * sy + (int64_t)sp * sp, 8)), 16);
    int64_t turn2 = turn_q24 * turn_q24;
    fm->turn2_q48 = turn2;
    for (int m = 0; m < AU_N_MEAS; m++) {
        const struct au_measure_info *mi = &au_measures[m];
        q16_t v = 0, w = wb;
        int32_t sig = 0, v24 = 0;   /* Q24 */
        switch (mi->kind) {
        case AU_K_DY:
        case AU_K_DX: {
            int axis = mi->kind == AU_K_DY ? 1 : 0;
            int64_t d = group_mean(h, mi->b, axis) - group_mean(h, mi->a, axis);
            if (mi->kind == AU_K_DX && d < 0) d = -d;
            v24 = iod2 > 0 ? avb_sat_i32(avb_div_round(d * 2 * 16777216, iod2)) : 0;
            v = (q16_t)avb_rshift_round(v24, 8);
            q16_t fs = wf;
            if (mi->side == 'L') fs = q16_mul(fs, side_l);
            if (mi->side == 'R') fs = q16_mul(fs, side_r);
            w = q16_mul(wd, fs);
            if (iod_occ || group_occluded(ps, mi->a) || group_occluded(ps, mi->b)) w = 0;
            int64_t rf_q24 = avb_isqrt64((uint64_t)(fs > 1024 ? fs : 1024) << 32);   /* sqrt(fs), Q24 */
            int64_t s0 = avb_rshift_round(base_q24 * au->g_q16[m], 16);
            int64_t s24 = avb_div_round(s0 << 24, rf_q24);
            sig = avb_sat_i32(avb_isqrt64((uint64_t)(s24 * s24 + turn2)));   /* Q24 */
            fm->lm_sig_q24[m] = avb_sat_i32(s24);
            fm->lm0_sig_q24[m] = avb_sat_i32(s0);
            break;
        }
        case AU_K_YAW: v = ps->yaw_q16; w = Q16_ONE; break;
        case AU_K_PITCH: v = ps->pitch_q16; w = Q16_ONE; break;
        case AU_K_ROLL: v = ps->roll_q16; w = Q16_ONE; break;
        }
        if (!fm->valid) w = 0;
        if (mi->kind != AU_K_DY && mi->kind != AU_K_DX) v24 = avb_sat_i32((int64_t)v * 256);
        fm->v[m] = v;
        fm->v_q24[m] = v24;
        fm->w[m] = w;
        fm->sig_q24[m] = sig;
        if (mi->kind != AU_K_DY && mi->kind != AU_K_DX) fm->lm_sig_q24[m] = fm->lm0_sig_q24[m] = 0;
        fm->follow_q16[m] = au_measure_pose_held(m) ? hold : Q16_ONE;
        o->meas_q16[m] = v;
        o->sigma_q16[m] = w > 0 ? avb_sat_i32(avb_rshift_round(sig, 8)) : Q16_MAX;
    }
}

/* First-order low-pass share for cutoff f_q16 (Hz) over dt (q16 s): alpha = r / (1 + r), r = 2 pi f dt. */
static q16_t lp_alpha(q16_t f_q16, q16_t dt)
{
    q16_t r = q16_mul(q16_mul(411775 /* 2 pi */, f_q16), dt);
    return q16_div(r, q16_add(Q16_ONE, r));
}

/* The weight filter's noise band: attack_sigmas x sigma_w + 0.01 (q16). */
static q16_t filter_band(const struct au *au, q16_t sigw)
{
    return q16_add(q16_mul(au->attack_q16, sigw), 655); /* + 0.01 */
}

/* The trend of the frames before where this frame's innovation x - y agrees with it, over the
 * band: the smaller of |trend| and the innovation on the trend's side (0 when they differ in
 * sign), signed as the trend (q16; 1 = one band). */
static q16_t onset_ratio(q16_t y, q16_t x, q16_t band, q16_t trend)
{
    q16_t e = x - y;
    q16_t ea = trend < 0 ? -e : e;
    q16_t tr = trend < 0 ? -trend : trend;
    if (ea < tr) tr = ea < 0 ? 0 : ea;
    q16_t u = q16_div(tr, band);
    return trend < 0 ? -u : u;
}

/* The onset ratio a left / right row's follow reads: its own, or both sides' together where they
 * agree in sign: (|u_a| + |u_b|) / sqrt 2 (the mean of two sides' independent trends has 1 / sqrt 2
 * of one side's noise, so a bilateral onset is told from noise as early as twice as strong a
 * one-sided one), at most twice the weaker side's (a one-sided onset, a wink, does not carry the
 * other side's small coupled move); the larger of that and the row's own. q16, >= 0. */
static q16_t pair_ratio(q16_t ua, q16_t ub)
{
    q16_t a = ua < 0 ? -ua : ua;
    if (!((ua > 0 && ub > 0) || (ua < 0 && ub < 0))) return a;
    q16_t b = ub < 0 ? -ub : ub;
    q16_t pr = q16_mul(a + b, 46341 /* 1 / sqrt 2 */);
    q16_t cap = 2 * (a < b ? a : b);
    if (pr > cap) pr = cap;
    return pr > a ? pr : a;
}

/* The share of a row's fast follow its head and its side allow (q16 0..1): the head's yaw gate
 * fast (q16), only towards a side with an AU channel (smoothstep across x = -0.05..0.05: a row's
 * other side, the jaw below rest, is no onset to follow); 0 with follow_hz 0. */
static q16_t follow_gate(const struct au *au, int m, q16_t x, q16_t fast)
{
    if (au->follow_hz_q16 <= 0 || fast <= 0) return 0;
    q16_t sx = smooth01(q16_div(x + 3277, 6554));
    return q16_mul(fast, (au_measures[m].ch_pos >= 0 ? sx : 0) + (au_measures[m].ch_neg >= 0 ? Q16_ONE - sx : 0));
}

/* The follow share of an onset ratio u (q16 >= 0): smoothstep over u = 0.5..0.9, times gate. */
static q16_t follow_share(q16_t u, q16_t gate)
{
    return q16_mul(smooth01(q16_div(u - 32768 /* 0.5 */, 26214 /* 0.4 */)), gate);
}

/* One step of the weight filter: the part of the innovation beyond the noise band of
 * attack_sigmas x sigma_w + 0.01 passes at once (an onset is followed within the frame, noise
 * inside the band is not), then a first-order pull towards the sample at the base cutoff fmin
 * (lowered to fmin x 0.1 / sigma_w for noisy samples) settles the rest of it. The trend (the
 * innovation x - y before the band, low-passed at trend_hz; NULL: none) tells a persistent offset
 * from noise, which averages out in it: by the follow share st (q16 0..1, follow_share of the
 * onset ratio of the frames before: beyond 0.5..0.9 of the band, on a near-frontal head) the
 * cutoff rises towards follow_hz, so the band's residual after an onset closes in 2..3 frames
 * instead of ~1 s. Continuous in its inputs: no decision a rounding difference could flip. */
static q16_t filter_step(const struct au *au, q16_t y, q16_t x, q16_t sigw, uint64_t dt_ns, q16_t st, q16_t *trend)
{
    if (dt_ns < 1000000) dt_ns = 1000000;
    if (dt_ns > 200000000) dt_ns = 200000000;
    q16_t dt = (q16_t)((dt_ns * 65536 + 500000000) / 1000000000);
    q16_t band = filter_band(au, sigw);
    q16_t e = x - y;
    if (trend) *trend += q16_mul(lp_alpha(au->trend_hz_q16, dt), e - *trend);
    if (e > band) y = x - band;
    else if (e < -band) y = x + band;
    q16_t fb = sigw > 6554 ? q16_mul(au->fmin_q16, q16_div(6554, sigw)) : au->fmin_q16;
    q16_t alpha = lp_alpha(fb, dt);
    if (st > 0) {
        q16_t ff = sigw > 6554 ? q16_mul(au->follow_hz_q16, q16_div(6554, sigw)) : au->follow_hz_q16;
        q16_t af = lp_alpha(ff, dt);   /* scaled down for noisy samples as the base cutoff */
        if (af > alpha) alpha += q16_mul(af - alpha, st);
    }
    return y + q16_mul(alpha, x - y);
}

/* The dead zone's opening after this frame's step (q16 0..1): this frame's opening share st
 * (open_share) closes that part of what is still shut (open + st (1 - open): a few frames of a
 * moderate onset open it as one strong frame does), as far as the filtered weight y reads beyond
 * half the zone's width dz (smoothstep over |y| = dz / 2..dz: a small move stays hidden); it
 * stays open while |y| stays beyond dz, closes the same way as the weight comes back to rest, and
 * on a turned head (fast, the follow's yaw gate). A still face's noise does not leave the zone:
 * it keeps the zone closed. */
static q16_t onset_open(q16_t open, q16_t st, q16_t y, q16_t dz, q16_t fast)
{
    q16_t a = y < 0 ? -y : y;
    q16_t h = dz >> 1;
    q16_t keep = h > 0 ? smooth01(q16_div(a - h, h)) : Q16_ONE;
    q16_t o = open + q16_mul(st, Q16_ONE - open);
    return q16_mul(q16_mul(o, keep), fast);
}

/* The nose-wing and mouth-width rows err in opposite directions on the two sides of a turned face
 * (the mouth and the nose wings shift against the nose midline: on the default scene at +30
 * degrees corner_out_L -0.040, corner_out_R +0.045 IOD from rest, their mean +0.004): each side
 * takes sym_q16 of its own two-sided weight and the rest from the pair's mean, so a turned face
 * reads the bilateral AU9 / AU14 / AU20 only. Both sides must be measured this frame. */
static void sym_pairs(const struct au *au, const struct face_meas *fm, q16_t xs[AU_N_MEAS])
{
    static const int pairs[2][2] = { { AU_M_NOSE_L, AU_M_NOSE_R }, { AU_M_WIDTH_L, AU_M_WIDTH_R } };
    q16_t c = fm->sym_q16;
    if (c >= Q16_ONE) return;
    for (int i = 0; i < 2; i++) {
        int a = pairs[i][0], b = pairs[i][1];
        if (fm->w[a] < au->conf_min_q16 || fm->w[b] < au->conf_min_q16) continue;
        q16_t mean = (q16_t)avb_rshift_round((int64_t)xs[a] + xs[b], 1);
        xs[a] = mean + q16_mul(c, xs[a] - mean);
        xs[b] = mean + q16_mul(c, xs[b] - mean);
    }
}

/* The left / right partner of row m (the rows of a pair are adjacent, L first), or -1. */
static int pair_of(int m)
{
    if (au_measures[m].side == 'L' && m + 1 < AU_N_LEARN && au_measures[m + 1].side == 'R') return m + 1;
    if (au_measures[m].side == 'R' && m > 0 && au_measures[m - 1].side == 'L') return m - 1;
    return -1;
}

/* How closed the eyes read (q16 0..1): the larger of either eye row's this-frame two-sided weight
 * and its filtered weight of the frames before, below rest, smoothstep over -0.1..-0.2. */
static q16_t eyes_shut(const struct au_person *p, const q16_t xs[AU_N_MEAS])
{
    q16_t shut = 0;
    for (int e = AU_M_EYE_L; e <= AU_M_EYE_R; e++) {
        q16_t c = -xs[e] > -p->filt_q16[e] ? -xs[e] : -p->filt_q16[e];
        c = smooth01(q16_div(c - 6554 /* 0.1 */, 6554 /* 0.1 */));
        if (c > shut) shut = c;
    }
    return shut;
}

/* How still the head is (q16 0..1): 1 while the yaw and the pitch (their two-sided rows, this
 * frame's against the filtered value of the frames before) move by up to 0.5 degrees a frame, 0
 * from 1.5 (smoothstep between: 15..45 degrees/s at 30 fps). While the head turns the fit lags
 * the face and the mouth and chin rows read the lag (the default scene's turn: 2 degrees a frame). */
/* |x| in degrees (q16) of a two-sided angle row's weight x (q16) whose span is deg degrees, at most 100 */
static q16_t angle_deg_q16(int64_t x, int deg)
{
    int64_t a = (x < 0 ? -x : x) * deg;
    return (q16_t)(a > 100 * (int64_t)Q16_ONE ? 100 * (int64_t)Q16_ONE : a);
}

static q16_t head_still(const struct au_person *p, const q16_t xs[AU_N_MEAS])
{
    if (!p->filt_init) return Q16_ONE;
    /* two-sided angle rows: yaw / 45 degrees, pitch / 30 degrees (au_measures.def) */
    q16_t ay = angle_deg_q16((int64_t)xs[AU_M_YAW] - p->filt_q16[AU_M_YAW], 45);
    q16_t ap = angle_deg_q16((int64_t)xs[AU_M_PITCH] - p->filt_q16[AU_M_PITCH], 30);
    return Q16_ONE - smooth01((ay > ap ? ay : ap) - 32768 /* 0.5 degree */);
}

/* How clearly the head turns (q16 0..1; move_sigma), the larger of two readings:
 * - a steady turn: for the yaw and the pitch (their two-sided rows), the smaller of this frame's
 *   move against the filtered value of the frames before and the trend of those frames (the
 *   low-passed innovation, trend_hz), 0 where they differ in sign; the larger angle, smoothstep over
 *   1.15..1.65 degrees a frame (the synthetic faces' head motion, up to 0.6 degrees a frame, reads
 *   up to 1.1 here with the filtered angle's lag);
 * - a turn's first large step: the yaw's frame-to-frame change (yaw_last_q16), smoothstep over
 *   2..2.75 degrees, as far as the trend of the frames before agrees in sign (smoothstep over its
 *   0.5..1.5 degrees a frame): a still head's pose noise (up to 1.5 degrees from frame to frame on
 *   the LFPW identities and the synthetic depth faces, alternating in sign) has no such trend.
 * The default scene's turns (2 degrees a frame) read 1 from their fourth frame, where the yaw's
 * step is 2.9 degrees. Updates yaw_last_q16. */
static q16_t head_turning(struct au_person *p, const q16_t xs[AU_N_MEAS])
{
    int64_t dy = (int64_t)xs[AU_M_YAW] - p->yaw_last_q16;
    p->yaw_last_q16 = xs[AU_M_YAW];
    if (!p->filt_init) return 0;
    static const int rows[2] = { AU_M_YAW, AU_M_PITCH }, deg[2] = { 45, 30 };   /* the rows' spans, degrees */
    q16_t a = 0;
    for (int i = 0; i < 2; i++) {
        int64_t d = (int64_t)xs[rows[i]] - p->filt_q16[rows[i]], t = p->trend_q16[rows[i]];
        if (!d || !t || (d > 0) != (t > 0)) continue;
        q16_t m = angle_deg_q16((d < 0 ? -d : d) < (t < 0 ? -t : t) ? d : t, deg[i]);
        if (m > a) a = m;
    }
    q16_t steady = smooth01((a - 75366 /* 1.15 degrees */) * 2);   /* over 0.5 degree */
    int64_t ty = p->trend_q16[AU_M_YAW];
    q16_t agree = dy && ty && (dy > 0) == (ty > 0) ? smooth01(angle_deg_q16(ty, 45) - 32768 /* 0.5 degree */) : 0;
    q16_t jump = q16_mul(smooth01(q16_div(angle_deg_q16(dy, 45) - 131072 /* 2 degrees */, 49152 /* 0.75 */)), agree);
    return steady > jump ? steady : jump;
}

/* 1: row m measures a point of an eye (the corners or the lids, 36..47): the fit moves those with
 * the lids in a blink (the brows and the nose wings are measured from the eye corners). */
static int eye_row(int m)
{
    for (int j = 0; j < 3; j++) {
        int a = au_measures[m].a[j], b = au_measures[m].b[j];
        if ((a >= 36 && a <= 47) || (b >= 36 && b <= 47)) return 1;
    }
    return 0;
}

/* The share of row m's dead zone this frame's onset opens (q16 0..1; onset_open scales it): the
 * row's own onset ratio u[m], smoothstep over 0.3..0.7 (below the follow's 0.5..0.9: the zone
 * reads the filtered weight, which noise moves less than the cutoff would), times gate
 * (follow_gate); for a left / right row only as far as the other side moves the same way
 * (smoothstep over its onset ratio 0..0.25 in this row's direction: a turning head's mouth-width
 * rows, one side out and the other in, keep the zone). The rows measured from an eye's points (eye_row) move with the lids in the fit: the
 * brows' zone opens only as far as the eyes read open (shut, eyes_shut: a blink's coupled brow
 * move stays inside it), the eye, lid and nose-wing rows' never (the other eye closes by 45..70 %
 * of a wink on the LFPW identities, the nose wings follow a blink for a few frames; docs/au.md). */
static q16_t open_share(const struct au *au, int m, const q16_t u[AU_N_MEAS], const uint8_t step[AU_N_MEAS], q16_t gate, q16_t shut)
{
    if (eye_row(m) && m > AU_M_BROW_OUT_R) return 0;
    q16_t so = q16_mul(smooth01(q16_div((u[m] < 0 ? -u[m] : u[m]) - 19661 /* 0.3 */, 26214 /* 0.4 */)), gate);
    int o = au->s.pair_onset ? pair_of(m) : -1;
    if (o >= 0) so = q16_mul(so, step[o] ? smooth01(4 * (u[m] < 0 ? -u[o] : u[o])) : 0);
    if (eye_row(m)) so = q16_mul(so, Q16_ONE - shut);
    return so;
}

/* The weight filter of every row of one measured face (x: this frame's two-sided weights): the
 * sample's sigma in weight units (the row's measured noise where it is below the model's), the
 * onset ratio of each row (both sides together for a left / right pair, pair_onset), the filter
 * step, the learning gate's filter, the dead zone's sigma and its opening. */
static void filter_rows(const struct au *au, struct au_person *p, const struct face_meas *fm, const q16_t xs[AU_N_MEAS], uint64_t dt)
{
    q16_t sw[AU_N_MEAS], swf[AU_N_MEAS], u[AU_N_MEAS];
    uint8_t step[AU_N_MEAS];
    /* a turning head: the rows the fit misplaces on it take move_sigma x head_turning more
     * uncertainty, in quadrature (Q24 squared, Q48) */
    int64_t mv_q24 = avb_rshift_round((int64_t)au->move_sig_q16 * head_turning(p, xs), 8);
    int64_t mv2_q48 = mv_q24 * mv_q24;
    for (int m = 0; m < AU_N_MEAS; m++) {
        int64_t r[3];
        range_of24(au, p, m, r);
        q16_t x = xs[m];
        /* the span on x's side, blended across x = -0.25..0.25 (sigma_w continuous in x, and not steep: the spans of a row differ up to 5x) */
        q16_t bl = q16_clamp(q16_div(x + 16384, 32768), 0, Q16_ONE);
        int64_t span = (r[1] - r[0]) + avb_rshift_round(bl * ((r[2] - r[1]) - (r[1] - r[0])), 16);   /* Q24 */
        int64_t mv2 = m < AU_N_LEARN && au_measure_move_misfit(m) ? mv2_q48 : 0;
        if (mv2 && au_measure_pose_held(m)) {   /* the pairs of sym_pairs: near-frontal only (the pair's mean takes over when turned) */
            int64_t mr = avb_rshift_round(mv_q24 * fm->sym_q16, 16);
            mv2 = mr * mr;
        }
        int64_t sig24 = fm->sig_q24[m];
        if (mv2) sig24 = (int64_t)avb_isqrt64((uint64_t)(sig24 * sig24 + mv2));
        q16_t sigw = span > 0 ? avb_sat_i32(avb_div_round(sig24 * 65536, span)) : Q16_MAX;
        /* the output filter and the dead zone take the row's measured noise where it is
         * below the model's (the head-turn term kept); the learning gate's filter the model's */
        q16_t sigw_f = sigw;
        q16_t sh = m < AU_N_LEARN && fm->w[m] >= au->conf_min_q16 ? noise_share(au, p, m, fm->v_q24[m], fm->lm0_sig_q24[m]) : Q16_ONE;
        if (sh < Q16_ONE && span > 0) {
            int64_t s24 = avb_rshift_round((int64_t)fm->lm_sig_q24[m] * sh, 16);
            int64_t sf = avb_isqrt64((uint64_t)(s24 * s24 + fm->turn2_q48 + mv2));   /* Q24 */
            sigw_f = avb_sat_i32(avb_div_round(sf * 65536, span));
        }
        sw[m] = sigw;
        swf[m] = sigw_f;
        step[m] = p->filt_init && fm->w[m] >= au->conf_min_q16;
        u[m] = step[m] ? onset_ratio(p->filt_q16[m], x, filter_band(au, sigw_f), p->trend_q16[m]) : 0;
        if (!p->filt_init) { p->filt_q16[m] = p->base_q16[m] = m < AU_N_LEARN ? 0 : x; p->sigw_q16[m] = sigw_f; }
    }
    q16_t shut = eyes_shut(p, xs), still = head_still(p, xs);
    for (int m = 0; m < AU_N_MEAS; m++) {
        if (!step[m]) continue;
        q16_t x = xs[m];
        int o = au->s.pair_onset ? pair_of(m) : -1;
        q16_t own = u[m] < 0 ? -u[m] : u[m];
        q16_t gate = follow_gate(au, m, x, fm->fast_q16);
        /* the follow reads the pair's onset, the dead zone's opening the row's own (open_share) */
        q16_t st = follow_share(o >= 0 && step[o] ? pair_ratio(u[m], u[o]) : own, gate);
        q16_t so = q16_mul(open_share(au, m, u, step, gate, shut), still);
        /* a turned head: the rows the landmark model misplaces hold their weight (section 4) */
        q16_t yn = filter_step(au, p->filt_q16[m], x, swf[m], dt, st, &p->trend_q16[m]);
        p->filt_q16[m] = p->filt_q16[m] + q16_mul(fm->follow_q16[m], yn - p->filt_q16[m]);
        /* the learning gate reads the filter without the fast follow: the follow
         * shapes the output only, not what the ranges learn (a fed-back gain there
         * amplified rounding differences between this path and the double one) */
        q16_t yb = filter_step(au, p->base_q16[m], x, sw[m], dt, 0, NULL);
        p->base_q16[m] = p->base_q16[m] + q16_mul(fm->follow_q16[m], yb - p->base_q16[m]);
        /* the dead zone's sigma rises at once and falls by 8 % of the gap a frame: the
         * filter state taken in while the head was turned (noisy, biased samples) does
         * not show as the head comes back and the zone would shrink */
        q16_t prev = p->sigw_q16[m];
        p->sigw_q16[m] = swf[m] >= prev ? swf[m] : prev + q16_mul(5243, swf[m] - prev);
        if (m < AU_N_LEARN) p->open_q16[m] = onset_open(p->open_q16[m], so, p->filt_q16[m], dead_width(au, p->sigw_q16[m]), fm->fast_q16);
    }
}

static void outputs(const struct au *au, const struct au_person *p, const struct face_meas *fm, struct au_face_out *o)
{
    for (int m = 0; m < AU_N_MEAS; m++) {
        range_of(au, p, m, o->range_q16[m]);
        o->two_q15[m] = q15_of_q16(dead_zone(au, m, p->filt_q16[m], p->sigw_q16[m], p->open_q16[m]));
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
        if (p->frames == 1)   /* a new face: its first sample is its rest until its data say otherwise */
            for (int m = 0; m < AU_N_LEARN; m++) {
                if (fm[k].w[m] < au->conf_min_q16) continue;
                int32_t v = fm[k].v_q24[m];
                p->c_q24[m][0] = v + au->exc_q24[m][0];
                p->c_q24[m][1] = v;
                p->c_q24[m][2] = v + au->exc_q24[m][1];
            }
        for (int m = 0; m < AU_N_LEARN; m++) {
            if (fm[k].w[m] < au->conf_min_q16) continue;
            p->sig_q24[m] = fm[k].sig_q24[m];
            q16_t y = p->base_q16[m], w = fm[k].w[m];
            /* a sample taken while the weight reads an expression (|w2| beyond 0.2..0.4) learns
             * at expressive_weight: it still shapes min and max, but a held expression does not
             * become the rest */
            /* only a side that has an AU channel reads as an expression (below rest the lip
             * gap is just a closed mouth: gating it would lock a rest captured by an open one) */
            int side_au = y > 0 ? au_measures[m].ch_pos >= 0 : au_measures[m].ch_neg >= 0;
            if (p->frames > au->learn_gate_frames && side_au) {
                /* smoothstep from |w2| = 0.2 (factor 1) to 0.4 (expressive_weight) */
                q16_t st = smooth01(q16_div((y < 0 ? -y : y) - 13107, 13107));
                w = q16_mul(w, Q16_ONE - q16_mul(q16_mul(Q16_ONE - au->expr_w_q16, st), p->gate_q16[m]));
            }
            hist_add(au, p, m, fm[k].v_q24[m], w);
        }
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
            q16_t xs[AU_N_MEAS];
            for (int m = 0; m < AU_N_MEAS; m++) {
                int64_t r[3];
                range_of24(au, p, m, r);
                xs[m] = two_sided(r, fm[k].v_q24[m]);
            }
            sym_pairs(au, &fm[k], xs);
            filter_rows(au, p, &fm[k], xs, dt);
            p->filt_init = 1;
            p->last_meas_ns = t_ns;
            o->valid = 1;
        }
        o->frames = p->frames;
        outputs(au, p, fm[k].valid ? &fm[k] : NULL, o);
    }
    return 0;
}
