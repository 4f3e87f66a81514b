/* SPDX-License-Identifier: Apache-2.0 */
/* test_kin_reg.c — exact integer depth tables and registration vs a double reference written the
 * way libfreenect computes them (float zero-plane values, doubles, x86 truncating conversions). */
#include <errno.h>
#include <stdint.h>
#include <stdlib.h>

#include "../support/test.h"
#include "core/log.h"
#include "kinect/kin_reg.h"
#include "kinect/kin_unpack.h"
#include "core/bytes.h"

static uint32_t fbits(float f) { uint32_t u; memcpy(&u, &f, 4); return u; }
static float bitsf(uint32_t u) { float f; memcpy(&f, &u, 4); return f; }

/* x86-64 cvttsd2si: truncation, "integer indefinite" INT32_MIN when out of range or NaN. */
static int32_t x86_i32(double v) { return (v > -2147483649.0 && v < 2147483648.0) ? (int32_t)v : INT32_MIN; }

static const int32_t real_params[29] = { 2048330528, 1964, 56, -26, 600, 6161, -13, 2825, 684, 5, 6434, 10062, 130801,
                                         0, 0, 170, 136, 2095986, 890, 763, 2096378, 134215474, 134217093, 134216989,
                                         134216925, 0, 134216984, 0, 134214659 };

static void calib(struct kin_calib *c, float e, float z, float p, uint16_t cs)
{
    memset(c, 0, sizeof *c);
    c->zp.emitter_dist_f32 = fbits(e);
    c->zp.rcmos_dist_f32 = fbits(2.3f);
    c->zp.ref_dist_f32 = fbits(z);
    c->zp.ref_pixel_f32 = fbits(p);
    c->const_shift = cs;
    memcpy(&c->reg, real_params, sizeof real_params);
}

static void ref_mm(const struct kin_calib *c, uint16_t out[2048])
{
    double e = bitsf(c->zp.emitter_dist_f32), z = bitsf(c->zp.ref_dist_f32), p = bitsf(c->zp.ref_pixel_f32);
    double cs = c->const_shift;
    for (int raw = 0; raw < 2048; raw++) {
        double fixed_ref_x = ((raw - (4.0 * cs / 1.0)) / 4.0) - 0.375;
        double metric = fixed_ref_x * p * 1.0;
        double v = 10.0 * ((metric * z / (e - metric)) + z);
        out[raw] = (uint16_t)x86_i32(v);
    }
    out[2047] = 0;
}

static void ref_shift(const struct kin_calib *c, int32_t out[KIN_MM_MAX])
{
    volatile float pq = bitsf(c->zp.ref_pixel_f32) * 2.0f; /* float arithmetic, as libfreenect */
    pq = pq * 10.0f;
    double pixel_size = 1.0 / pq;
    double pb = (double)2.4f * pixel_size * 10.0;
    double rp = (double)bitsf(c->zp.ref_dist_f32) * pixel_size * 10.0;
    for (int i = 0; i < KIN_MM_MAX; i++) {
        double cd = i * pixel_size;
        out[i] = x86_i32(((pb * (cd - rp) / cd) + 0.375) * 256.0);
    }
}

static void ref_pixels(const int32_t *pr, int32_t *xq8, int32_t *yv)
{
    /* the recurrences in libfreenect's variable order; doubles for the final conversion */
    int64_t AX = pr[1], BX = pr[2], CX = pr[3], DX = pr[4], AY = pr[6], BY = pr[7], CY = pr[8], DY = pr[9];
    int64_t dX0 = (int32_t)((uint32_t)pr[5] << 13) >> 4, dY0 = (int32_t)((uint32_t)pr[10] << 13) >> 4;
    int64_t dXdX0 = (int32_t)((uint32_t)pr[17] << 11) >> 3, dXdY0 = (int32_t)((uint32_t)pr[18] << 11) >> 3;
    int64_t dYdX0 = (int32_t)((uint32_t)pr[19] << 11) >> 3, dYdY0 = (int32_t)((uint32_t)pr[20] << 11) >> 3;
    int64_t dXdXdX0 = (int32_t)((uint32_t)pr[21] << 8), dYdXdX0 = (int32_t)((uint32_t)pr[22] << 8);
    int64_t dXdXdY0 = (int32_t)((uint32_t)pr[23] << 8), dYdXdY0 = (int32_t)((uint32_t)pr[24] << 8);
    int64_t dYdYdX0 = (int32_t)((uint32_t)pr[26] << 8), dYdYdY0 = (int32_t)((uint32_t)pr[28] << 8);
    int i = 0;
    for (int row = 0; row < 480; row++) {
        dXdXdX0 += CX; dXdX0 += dYdXdX0 >> 8; dYdXdX0 += DX; dX0 += dYdX0 >> 6; dYdX0 += dYdYdX0 >> 8; dYdYdX0 += BX;
        dXdXdY0 += CY; dXdY0 += dYdXdY0 >> 8; dYdXdY0 += DY; dY0 += dYdY0 >> 6; dYdY0 += dYdYdY0 >> 8; dYdYdY0 += BY;
        int64_t a = dXdXdY0, b = dXdY0, cy = dY0, d = dXdXdX0, e = dXdX0, cx = dX0;
        for (int col = 0; col < 640; col++, i++) {
            double nx = col + cx * (1.0 / (1 << 17)) + 1, ny = row + cy * (1.0 / (1 << 17)) + 1;
            if (nx < 0 || ny < 0 || nx >= 640 || ny >= 480) nx = 1280;
            xq8[i] = (int32_t)(nx * 256);
            yv[i] = (int32_t)ny;
            cx += e >> 6; e += d >> 8; d += AX;
            cy += b >> 6; b += a >> 8; a += AY;
        }
    }
}

TEST(float_bits_to_q40_exact)
{
    static const float vals[] = { 7.5f, 2.4f, 120.0f, 0.1042f, 2.3f, 1e-3f, 100000.0f };
    for (unsigned i = 0; i < AVB_COUNTOF(vals); i++) {
        int64_t q;
        CHECK_EQ_INT(kin_f32_to_q40(fbits(vals[i]), &q, "t"), 0);
        CHECK(ldexp((double)q, -40) == (double)vals[i]);
    }
    int64_t q;
    CHECK_EQ_INT(kin_f32_to_q40(fbits(-1.0f), &q, "neg"), -EINVAL);
    CHECK_EQ_INT(kin_f32_to_q40(0x7F800000u, &q, "inf"), -EINVAL);
    CHECK_EQ_INT(kin_f32_to_q40(fbits(1e-20f), &q, "tiny"), -EINVAL);
    CHECK_EQ_INT(kin_f32_to_q40(fbits(1e7f), &q, "huge"), -EINVAL);
    CHECK_EQ_INT(kin_f32_to_q40(0, &q, "zero"), -EINVAL);
}

TEST(mm_table_hand_value_and_vs_double)
{
    struct kin_calib c;
    calib(&c, 7.5f, 120.0f, 0.1042f, 200);
    uint16_t mm[2048], ref[2048];
    CHECK_EQ_INT(kin_reg_mm_table(&c, mm), 0);
    CHECK_EQ_INT(mm[800], 1193);  /* 10 (m Z / (E - m) + Z), m = (-0.375) 0.1042 = 1193.78 */
    CHECK_EQ_INT(mm[812], 1245);
    CHECK_EQ_INT(mm[1018], 4838);
    CHECK_EQ_INT(mm[2047], 0);
    /* several calibrations, including ones where the singularity E = m falls inside 0..2046 */
    static const float ps[][3] = { { 7.5f, 120.0f, 0.1042f }, { 7.5f, 120.0f, 0.1052f }, { 7.48f, 119.6f, 0.1038f },
                                   { 7.5f, 120.0f, 0.2f } };
    static const uint16_t css[] = { 200, 180, 250, 0 };
    int total_bad = 0, n = 0;
    for (unsigned a = 0; a < 4; a++)
        for (unsigned b = 0; b < 4; b++) {
            calib(&c, ps[a][0], ps[a][1], ps[a][2], css[b]);
            kin_reg_mm_table(&c, mm);
            ref_mm(&c, ref);
            for (int i = 0; i < 2048; i++) { total_bad += mm[i] != ref[i]; n++; }
        }
    NOTE("mm table: %d of %d entries differ from the double reference", total_bad, n);
    CHECK_EQ_INT(total_bad, 0);
}

TEST(shift_table_vs_double)
{
    struct kin_calib c;
    static const float zp[][3] = { { 7.5f, 120.0f, 0.1042f }, { 7.5f, 120.0f, 0.1052f }, { 7.48f, 119.6f, 0.1038f } };
    int32_t s[KIN_MM_MAX], ref[KIN_MM_MAX];
    int bad = 0;
    for (unsigned a = 0; a < 3; a++) {
        calib(&c, zp[a][0], zp[a][1], zp[a][2], 200);
        CHECK_EQ_INT(kin_reg_shift_table(&c, s), 0);
        ref_shift(&c, ref);
        for (int i = 0; i < KIN_MM_MAX; i++) bad += s[i] != ref[i];
    }
    CHECK_EQ_INT(bad, 0);
    calib(&c, 7.5f, 120.0f, 0.1042f, 200);
    kin_reg_shift_table(&c, s);
    /* at the reference distance (1200 mm) the shift is B (d - 10 Z)/... = 0 px + 0.375 -> 96 */
    CHECK_EQ_INT(s[1200], 96);
    CHECK(s[500] < s[1200] && s[1200] < s[5000]); /* nearer -> more negative shift */
    CHECK_EQ_INT(s[0], INT32_MIN);
}

TEST(pixel_table_vs_double_and_plausible)
{
    static int32_t xq8[640 * 480], rx[640 * 480], ry[640 * 480];
    static int16_t y[640 * 480];
    struct kin_reg_params p;
    memcpy(&p, real_params, sizeof p);
    kin_reg_pixel_table(&p, xq8, y);
    ref_pixels(real_params, rx, ry);
    int bad = 0, outside = 0;
    for (int i = 0; i < 640 * 480; i++) {
        bad += xq8[i] != rx[i] || y[i] != ry[i];
        outside += xq8[i] == 1280 * 256;
    }
    CHECK_EQ_INT(bad, 0);
    /* the centre pixel maps within a few tens of pixels of itself */
    int c = 240 * 640 + 320;
    NOTE("centre (320,240) -> (%.2f, %d); %d pixels map outside", xq8[c] / 256.0, y[c], outside);
    CHECK(abs(xq8[c] / 256 - 320) < 40 && abs(y[c] - 240) < 40);
    CHECK(outside < 640 * 480 / 4);
}

TEST(registration_real_frame_vs_reference)
{
    const char *dir = test_shared_data();
    if (!dir) SKIP("../shared/data absent");
    char path[4200];
    if (strlen(dir) > 4000) SKIP("data path too long");
    snprintf(path, sizeof path, "%.4000s/kinect/webnect/depth.11bit.raw", dir);
    FILE *f = fopen(path, "rb");
    if (!f) SKIP("kinect/webnect/depth.11bit.raw missing");
    static uint8_t packed[422400];
    size_t n = fread(packed, 1, sizeof packed, f);
    fclose(f);
    CHECK_EQ_INT(n, sizeof packed);
    static uint16_t raw[640 * 480], mm[640 * 480], reg_out[640 * 480], ref_out[640 * 480];
    kin_unpack11(packed, sizeof packed, raw, 640 * 480);
    static uint8_t mem[4 << 20];
    struct avb_arena a;
    avb_arena_init(&a, "reg", mem, sizeof mem);
    struct kin_calib c;
    calib(&c, 7.5f, 120.0f, 0.1042f, 200);
    c.pad_start_lines = 0;
    static struct kin_reg r;
    CHECK_EQ_INT(kin_reg_init(&r, &c, &a), 0);
    kin_depth_to_mm(&r, raw, mm, 640 * 480);
    int lo = 99999, hi = 0;
    for (int i = 0; i < 640 * 480; i++)
        if (raw[i] != 2047) { if (mm[i] < lo) lo = mm[i]; if (mm[i] > hi) hi = mm[i]; }
        else CHECK(mm[i] == 0);
    CHECK_EQ_INT(lo, 1245);
    CHECK_EQ_INT(hi, 4838);
    kin_depth_register(&r, raw, reg_out);
    /* reference: libfreenect-style double tables applied by the same rule */
    static uint16_t rmm[2048];
    static int32_t rsh[KIN_MM_MAX], rx[640 * 480], ry[640 * 480];
    ref_mm(&c, rmm);
    ref_shift(&c, rsh);
    ref_pixels(real_params, rx, ry);
    memset(ref_out, 0, sizeof ref_out);
    int mapped = 0;
    for (int i = 0; i < 640 * 480; i++) {
        uint16_t d = rmm[raw[i]];
        if (d == 0 || d >= 10000) continue;
        uint32_t nx = (uint32_t)((rx[i] + rsh[d]) / 256), ny = (uint32_t)ry[i];
        if (nx >= 640) continue;
        uint32_t t = ny * 640 + nx;
        if (t >= 640 * 480) continue;
        if (ref_out[t] == 0 || ref_out[t] > d) ref_out[t] = d;
    }
    int bad = 0;
    for (int i = 0; i < 640 * 480; i++) { bad += reg_out[i] != ref_out[i]; mapped += reg_out[i] != 0; }
    CHECK_EQ_INT(bad, 0);
    NOTE("registered: %d of %d pixels carry depth", mapped, 640 * 480);
    CHECK(mapped > 640 * 480 / 2);
}

int main(void)
{
    avb_log_set_level(AVB_LOG_ERROR);
    RUN(float_bits_to_q40_exact);
    RUN(mm_table_hand_value_and_vs_double);
    RUN(shift_table_vs_double);
    RUN(pixel_table_vs_double_and_plausible);
    RUN(registration_real_frame_vs_reference);
    return test_summary();
}
