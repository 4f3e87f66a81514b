/* SPDX-License-Identifier: Apache-2.0 */
/* kin_reg.c — exact integer depth tables and registration (see kin_reg.h for the formulas). */
#include "kinect/kin_reg.h"

#include <errno.h>
#include <string.h>

#include "core/log.h"

__extension__ typedef __int128 i128;
#define Q40 40

int kin_f32_to_q40(uint32_t bits, int64_t *q40, const char *field)
{
    uint32_t ex = bits >> 23 & 0xFF, man = bits & 0x7FFFFF;
    if (bits >> 31 || ex == 0xFF || ex == 0) {
        LOG_E("kinect", "calibration %s: float bits 0x%08x are not a positive normal number", field, bits);
        return -EINVAL;
    }
    int64_t m = (int64_t)(man | 0x800000);
    int sh = (int)ex - 150 + Q40; /* value = m * 2^(ex-150) */
    if (sh > 38) {
        LOG_E("kinect", "calibration %s: float bits 0x%08x too large (>= 2^21)", field, bits);
        return -EINVAL;
    }
    if (sh < 0) {
        if (sh < -24 || (m & ((1LL << -sh) - 1))) {
            LOG_E("kinect", "calibration %s: float bits 0x%08x below 2^-40 resolution", field, bits);
            return -EINVAL;
        }
        *q40 = m >> -sh;
    } else {
        *q40 = m << sh;
    }
    return 0;
}

/* Rounds a positive Q40 value to 24 significant bits, nearest-even: what float arithmetic does. */
static int64_t round_to_float(int64_t v)
{
    int nb = 64 - __builtin_clzll((unsigned long long)v);
    if (nb <= 24) return v;
    int s = nb - 24;
    int64_t rem = v & ((1LL << s) - 1), half = 1LL << (s - 1);
    v >>= s;
    if (rem > half || (rem == half && (v & 1))) v++;
    return v << s;
}

struct zp_q40 { int64_t e, rc, z, p; };

static int zp_decode(const struct kin_calib *c, struct zp_q40 *q)
{
    int r = kin_f32_to_q40(c->zp.emitter_dist_f32, &q->e, "dcmos_emitter_dist");
    if (!r) r = kin_f32_to_q40(KIN_RCMOS_F32, &q->rc, "dcmos_rcmos_dist");
    if (!r) r = kin_f32_to_q40(c->zp.ref_dist_f32, &q->z, "reference_distance");
    if (!r) r = kin_f32_to_q40(c->zp.ref_pixel_f32, &q->p, "reference_pixel_size");
    return r;
}

/* x86-64 double -> int32 conversion of an exact truncated value: out of range -> INT32_MIN. */
static int32_t to_i32(i128 v) { return (v > INT32_MAX || v < INT32_MIN) ? INT32_MIN : (int32_t)v; }

int kin_reg_mm_table(const struct kin_calib *c, uint16_t out[2048])
{
    struct zp_q40 q;
    int r = zp_decode(c, &q);
    if (r) return r;
    i128 num = (i128)80 * q.z * q.e; /* Q80 */
    for (int raw = 0; raw < 2048; raw++) {
        int64_t k = 2LL * raw - 8LL * c->const_shift - 3;
        int64_t den = 8 * q.e - k * q.p; /* Q40 */
        out[raw] = den == 0 ? 0 : (uint16_t)to_i32(num / ((i128)den * ((i128)1 << Q40))); /* den < 0 for large raw: multiply, a left shift of a negative value is undefined */
    }
    out[KIN_RAW_NONE] = 0;
    return 0;
}

int kin_reg_shift_table(const struct kin_calib *c, int32_t out[KIN_MM_MAX])
{
    struct zp_q40 q;
    int r = zp_decode(c, &q);
    if (r) return r;
    int64_t qq = round_to_float(20 * q.p); /* float(float(2P) * 10): 2P is exact */
    out[0] = INT32_MIN;                    /* -inf in libfreenect; never used (0 mm = no value) */
    for (int d = 1; d < KIN_MM_MAX; d++) {
        i128 num = (i128)2560 * q.rc * (((i128)d << Q40) - 10 * (i128)q.z) + ((i128)96 * qq * d << Q40);
        i128 den = (i128)qq * d << Q40;
        out[d] = to_i32(num / den);
    }
    return 0;
}

/* The firmware's 32-bit pre-scaling of the start values (libfreenect keeps the shifts separate so
 * that the intermediate wraps in 32 bits). */
static int64_t pre_13_4(int32_t v) { return (int32_t)((uint32_t)v << 13) >> 4; }
static int64_t pre_11_3(int32_t v) { return (int32_t)((uint32_t)v << 11) >> 3; }
static int64_t pre_8(int32_t v) { return (int32_t)((uint32_t)v << 8); }

/* One output coordinate's forward differences, Q17 after the pre-scaling: the value v, its first
 * and second differences along a row (c, cc), down the image (r, rr) and the row change of c (cr).
 * x and y run the same recurrence with their own coefficients (a: along a row; b, c, d: per row). */
struct reg_axis { int64_t v, c, cc, cr, r, rr; };

static void axis_next_row(struct reg_axis *s, int32_t b, int32_t c, int32_t d)
{
    s->cc += c;
    s->c += s->cr >> 8;
    s->cr += d;
    s->v += s->r >> 6;
    s->r += s->rr >> 8;
    s->rr += b;
}

static void axis_next_col(struct reg_axis *s, int32_t a)
{
    s->v += s->c >> 6;
    s->c += s->cc >> 8;
    s->cc += a;
}

void kin_reg_pixel_table(const struct kin_reg_params *p, int32_t *x_q8, int16_t *y_out)
{
    struct reg_axis x = { pre_13_4(p->dx_start), pre_11_3(p->dxdx_start), pre_8(p->dxdxdx_start),
                          pre_8(p->dydxdx_start), pre_11_3(p->dydx_start), pre_8(p->dydydx_start) };
    struct reg_axis y = { pre_13_4(p->dy_start), pre_11_3(p->dxdy_start), pre_8(p->dxdxdy_start),
                          pre_8(p->dydxdy_start), pre_11_3(p->dydy_start), pre_8(p->dydydy_start) };
    size_t i = 0;
    for (int row = 0; row < KIN_DEPTH_H; row++) {
        axis_next_row(&x, p->bx, p->cx, p->dx);
        axis_next_row(&y, p->by, p->cy, p->dy);
        struct reg_axis cx = x, cy = y;
        for (int col = 0; col < KIN_DEPTH_W; col++, i++) {
            int64_t vx = ((int64_t)(col + 1) << 17) + cx.v; /* (x + dx + 1) in Q17 */
            int64_t vy = ((int64_t)(row + 1) << 17) + cy.v;
            int out = vx < 0 || vy < 0 || vx >= ((int64_t)KIN_DEPTH_W << 17) || vy >= ((int64_t)KIN_DEPTH_H << 17);
            x_q8[i] = out ? 2 * KIN_DEPTH_W * 256 : (int32_t)(vx >> 9);
            y_out[i] = (int16_t)(vy >= 0 ? vy >> 17 : -((-vy) >> 17)); /* C truncation toward 0 */
            axis_next_col(&cx, p->ax);
            axis_next_col(&cy, p->ay);
        }
    }
}

int kin_reg_init(struct kin_reg *r, const struct kin_calib *c, struct avb_arena *a)
{
    int e = kin_reg_mm_table(c, r->raw_to_mm);
    if (!e) e = kin_reg_shift_table(c, r->shift_q8);
    if (e) return e;
    for (int raw = 0; raw < 2048; raw++) {
        uint16_t mm = r->raw_to_mm[raw];
        r->raw_shift_q8[raw] = (mm == 0 || mm >= KIN_MM_MAX) ? KIN_SHIFT_NONE : r->shift_q8[mm];
    }
    r->x_q8 = AVB_ARENA_NEW(a, int32_t, KIN_DEPTH_W * KIN_DEPTH_H, "kinect reg x");
    r->y = AVB_ARENA_NEW(a, int16_t, KIN_DEPTH_W * KIN_DEPTH_H, "kinect reg y");
    r->row_base = AVB_ARENA_NEW(a, int32_t, KIN_DEPTH_W * KIN_DEPTH_H, "kinect reg row base");
    if (!r->x_q8 || !r->y || !r->row_base) return -ENOMEM;
    kin_reg_pixel_table(&c->reg, r->x_q8, r->y);
    r->target_offset = (uint32_t)KIN_DEPTH_H * c->pad_start_lines;
    for (size_t i = 0; i < (size_t)KIN_DEPTH_W * KIN_DEPTH_H; i++)
        r->row_base[i] = (int32_t)r->y[i] * KIN_DEPTH_W - (int32_t)r->target_offset;
    return 0;
}

void kin_depth_to_mm(const struct kin_reg *r, const uint16_t *raw, uint16_t *mm, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        uint16_t v = r->raw_to_mm[raw[i] & 0x7FF];
        mm[i] = v < KIN_MM_MAX ? v : KIN_MM_MAX;
    }
}

void kin_depth_register(const struct kin_reg *r, const uint16_t *raw, uint16_t *out)
{
    const uint32_t n = KIN_DEPTH_W * KIN_DEPTH_H;
    memset(out, 0, n * sizeof *out);
    for (uint32_t i = 0; i < n; i++) {
        uint16_t mm = r->raw_to_mm[raw[i] & 0x7FF];
        if (mm == 0 || mm >= KIN_MM_MAX) continue;
        uint32_t nx = (uint32_t)((r->x_q8[i] + r->shift_q8[mm]) / 256);
        if (nx >= KIN_DEPTH_W) continue;
        uint32_t t = (uint32_t)(int32_t)r->y[i] * KIN_DEPTH_W + nx - r->target_offset;
        if (t >= n) continue;
        if (out[t] == 0 || out[t] > mm) out[t] = mm;
    }
}

void kin_calib_from_values(struct kin_calib *c, const float zero_plane[4], const int32_t reg[29],
                           const uint16_t pad[3], uint16_t const_shift)
{
    _Static_assert(sizeof c->reg == 29 * sizeof(int32_t), "29 registration parameters in wire order");
    memset(c, 0, sizeof *c);
    memcpy(&c->zp.emitter_dist_f32, &zero_plane[0], 4); /* the IEEE bits, as the device sends them */
    memcpy(&c->zp.rcmos_dist_f32, &zero_plane[1], 4);
    memcpy(&c->zp.ref_dist_f32, &zero_plane[2], 4);
    memcpy(&c->zp.ref_pixel_f32, &zero_plane[3], 4);
    memcpy(&c->reg, reg, sizeof c->reg);
    c->pad_start_lines = pad[0];
    c->pad_end_lines = pad[1];
    c->pad_cropping_lines = pad[2];
    c->const_shift = const_shift;
}
