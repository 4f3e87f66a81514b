/* SPDX-License-Identifier: Apache-2.0 */
/* Fixed point against double: worked examples, edge cases, random inputs with stated bounds. */
#include "../support/test.h"
#include "core/fixed.h"
#include <stdint.h>

#define N_RANDOM 200000
#define LSB16 (1.0 / 65536.0)
#define LSB30 (1.0 / 1073741824.0)

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static uint64_t rnd64(void) /* splitmix64 */
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
/* Random int32 with a random magnitude (so small values are as common as huge ones). */
static int32_t rnd_i32(void)
{
    uint64_t r = rnd64();
    int bits = (int)(r % 32);
    int32_t v = (int32_t)((r >> 8) & ((1ull << bits) - 1));
    if ((r >> 5) & 1) v = -v;
    if ((r & 0xff) == 7) v = (int32_t)(uint32_t)(r >> 32); /* occasionally anything */
    return v;
}
static double clampd(double v, double lo, double hi) { return v < lo ? lo : v > hi ? hi : v; }

TEST(worked_examples_from_header)
{
    CHECK_EQ_INT(q16_from_double(1.5), 98304);
    CHECK_EQ_INT(q16_from_double(-0.25), -16384);
    CHECK_EQ_INT(q16_mul(98304, -16384), -24576);
    CHECK_EQ_INT(q16_div(Q16_ONE, 3 * Q16_ONE), 21845);
    CHECK_EQ_INT(q16_sqrt(2 * Q16_ONE), 92682);
    CHECK_EQ_INT(q16_from_double(3.14159265358979), Q16_PI);
    CHECK_EQ_INT(q16_atan2(Q16_ONE, -Q16_ONE), 154416);
    CHECK_EQ_INT(q15_from_double(0.5), 16384);
    CHECK_EQ_INT(q15_from_double(0.75), 24576);
    CHECK_EQ_INT(q15_mul(16384, 24576), 12288);
    CHECK_EQ_INT(q15_from_double(1.0), 32767);
    CHECK_EQ_INT(q30_from_double(0.86602540378443865), 929887697);
    CHECK_EQ_INT(q30_mul(Q30_ONE, 929887697), 929887697);
    CHECK_EQ_INT(avb_fixed_from_double(1234.5625, 4), 19753);
    /* mixed formats: 1234.5625 mm (mm_q4) times cos 30 deg (q30) = 1069.1625 mm -> 17106.6 -> 17107 */
    CHECK_EQ_INT(avb_mul_shift(19753, 929887697, 30), 17107);
    CHECK_EQ_INT(avb_mul_shift(-19753, 929887697, 30), -17107);
    CHECK_EQ_INT(avb_mul_shift(INT32_MIN, INT32_MIN, 1), INT32_MAX);
}

TEST(rounding_is_symmetric_ties_away_from_zero)
{
    CHECK_EQ_INT(avb_rshift_round(3, 1), 2);
    CHECK_EQ_INT(avb_rshift_round(-3, 1), -2);
    CHECK_EQ_INT(avb_rshift_round(-1, 1), -1);
    CHECK_EQ_INT(avb_rshift_round(-5, 2), -1);
    CHECK_EQ_INT(avb_rshift_round(-6, 2), -2);
    CHECK_EQ_INT(avb_div_round(-7, 2), -4);
    CHECK_EQ_INT(avb_div_round(7, -2), -4);
    CHECK_EQ_INT(avb_div_round(-5, 3), -2);
    CHECK_EQ_INT(avb_div_round(-4, 3), -1);
    CHECK_EQ_INT(q16_from_double(-1.5 * LSB16), -2);
    CHECK_EQ_INT(q16_from_double(-0.5 * LSB16), -1);
    CHECK_EQ_INT(q16_from_double(-0.49 * LSB16), 0);
    CHECK_EQ_INT(q16_to_int(-98304), -2); /* -1.5 */
    CHECK_EQ_INT(q16_to_int(-98303), -1);
    CHECK_EQ_INT(q16_to_int(Q16_MIN), -32768);
    CHECK_EQ_INT(q16_to_int(Q16_MAX), 32768);
    for (int i = 0; i < N_RANDOM; i++) {
        int32_t a = rnd_i32(), b = rnd_i32();
        if (a == INT32_MIN || b == 0) continue;
        q16_t m = q16_mul(a, b), d = q16_div(a, b);
        if (m == Q16_MIN || m == Q16_MAX || d == Q16_MIN || d == Q16_MAX) continue; /* saturation is not odd */
        if (q16_mul(-a, b) != -m || q16_div(-a, b) != -d) {
            CHECK(!"q16_mul/q16_div not odd");
            NOTE("a=%d b=%d", a, b);
            break;
        }
    }
}

TEST(conversions_saturate_and_round)
{
    CHECK_EQ_INT(q16_from_double(1e10), Q16_MAX);
    CHECK_EQ_INT(q16_from_double(-1e10), Q16_MIN);
    CHECK_EQ_INT(q16_from_double(32768.0), Q16_MAX);
    CHECK_EQ_INT(q16_from_double(-32768.0), Q16_MIN);
    CHECK_EQ_INT(q16_from_double(NAN), 0);
    CHECK_EQ_INT(q16_from_double(INFINITY), Q16_MAX);
    CHECK_EQ_INT(q15_from_double(-1.0), Q15_MIN);
    CHECK_EQ_INT(q15_from_double(-2.0), Q15_MIN);
    CHECK_EQ_INT(q15_from_q16(Q16_ONE), Q15_MAX);
    CHECK_EQ_INT(q15_from_q16(-Q16_ONE), Q15_MIN);
    CHECK_EQ_INT(q16_from_q15(Q15_MIN), -Q16_ONE);
    CHECK_EQ_INT(q30_from_q16(2 * Q16_ONE), Q30_MAX);
    CHECK_EQ_INT(q30_from_q16(-2 * Q16_ONE), Q30_MIN);
    CHECK_EQ_INT(q16_from_q30(Q30_MIN), -2 * Q16_ONE);
    CHECK_EQ_INT(q16_from_int(40000), Q16_MAX);
    CHECK_EQ_INT(q16_from_int(-32768), Q16_MIN);
    double worst = 0;
    for (int i = 0; i < N_RANDOM; i++) {
        double x = ((double)(rnd64() >> 11) / 9007199254740992.0 - 0.5) * 70000.0;
        q16_t q = q16_from_double(x);
        double ref = clampd(x, q16_to_double(Q16_MIN), q16_to_double(Q16_MAX));
        double e = fabs(q16_to_double(q) - ref);
        if (e > worst) worst = e;
    }
    NOTE("q16_from_double max error %.3f LSB", worst / LSB16);
    CHECK(worst <= 0.5 * LSB16);
}

TEST(add_sub_saturate)
{
    CHECK_EQ_INT(q16_add(Q16_MAX, 1), Q16_MAX);
    CHECK_EQ_INT(q16_sub(Q16_MIN, 1), Q16_MIN);
    CHECK_EQ_INT(q16_add(Q16_MIN, Q16_MIN), Q16_MIN);
    CHECK_EQ_INT(q16_sub(0, Q16_MIN), Q16_MAX);
    CHECK_EQ_INT(q15_add(30000, 30000), Q15_MAX);
    CHECK_EQ_INT(q15_sub(-30000, 30000), Q15_MIN);
    CHECK_EQ_INT(q30_add(Q30_ONE, Q30_ONE), Q30_MAX);
    for (int i = 0; i < N_RANDOM; i++) {
        int32_t a = rnd_i32(), b = rnd_i32();
        double s = clampd((double)a + b, INT32_MIN, INT32_MAX), d = clampd((double)a - b, INT32_MIN, INT32_MAX);
        if (q16_add(a, b) != (int32_t)s || q16_sub(a, b) != (int32_t)d) {
            CHECK(!"add/sub mismatch");
            NOTE("a=%d b=%d", a, b);
            break;
        }
    }
}

TEST(mul_div_recip_against_double)
{
    CHECK_EQ_INT(q16_mul(Q16_MIN, Q16_MIN), Q16_MAX);
    CHECK_EQ_INT(q16_mul(Q16_MIN, Q16_ONE), Q16_MIN);
    CHECK_EQ_INT(q16_mul(Q16_MIN, -Q16_ONE), Q16_MAX);
    CHECK_EQ_INT(q16_mul(1, 1), 0);   /* 2^-32 rounds to 0 */
    CHECK_EQ_INT(q16_mul(1, 32768), 1); /* exactly half an LSB rounds away */
    CHECK_EQ_INT(q16_mul(-1, 32768), -1);
    CHECK_EQ_INT(q16_div(5, 0), Q16_MAX);
    CHECK_EQ_INT(q16_div(-5, 0), Q16_MIN);
    CHECK_EQ_INT(q16_div(0, 0), 0);
    CHECK_EQ_INT(q16_div(Q16_MIN, -Q16_ONE), Q16_MAX);
    CHECK_EQ_INT(q16_div(Q16_MIN, Q16_ONE), Q16_MIN);
    CHECK_EQ_INT(q16_div(Q16_MIN, Q16_MIN), Q16_ONE);
    CHECK_EQ_INT(q16_recip(0), Q16_MAX);
    CHECK_EQ_INT(q16_recip(1), Q16_MAX);
    CHECK_EQ_INT(q16_recip(-2 * Q16_ONE), -32768);
    double wm = 0, wd = 0, wr = 0, w15 = 0, w30 = 0, wmq = 0;
    const double lo = q16_to_double(Q16_MIN), hi = q16_to_double(Q16_MAX);
    for (int i = 0; i < N_RANDOM; i++) {
        q16_t a = rnd_i32(), b = rnd_i32();
        double da = q16_to_double(a), db = q16_to_double(b);
        double e = fabs(q16_to_double(q16_mul(a, b)) - clampd(da * db, lo, hi));
        if (e > wm) wm = e;
        if (b) {
            e = fabs(q16_to_double(q16_div(a, b)) - clampd(da / db, lo, hi));
            if (e > wd) wd = e;
            e = fabs(q16_to_double(q16_recip(b)) - clampd(1.0 / db, lo, hi));
            if (e > wr) wr = e;
        }
        q15_t c = (q15_t)rnd64(), d = (q15_t)rnd64();
        e = fabs(q15_to_double(q15_mul(c, d)) - clampd(q15_to_double(c) * q15_to_double(d), -1, 32767 / 32768.0));
        if (e > w15) w15 = e;
        e = fabs(q16_to_double(q16_mul_q15(a, c)) - clampd(da * q15_to_double(c), lo, hi));
        if (e > wmq) wmq = e;
        q30_t x = (q30_t)rnd64(), y = (q30_t)rnd64();
        e = fabs(q30_to_double(q30_mul(x, y)) - clampd(q30_to_double(x) * q30_to_double(y), -2, q30_to_double(Q30_MAX)));
        if (e > w30) w30 = e;
    }
    NOTE("max error in LSB: q16_mul %.4f q16_div %.4f q16_recip %.4f q15_mul %.4f q16_mul_q15 %.4f q30_mul %.4f",
         wm / LSB16, wd / LSB16, wr / LSB16, w15 * 32768, wmq / LSB16, w30 / LSB30);
    /* 0.5 LSB from rounding, plus double's own rounding of products near 2^62 (< 0.01 LSB). */
    CHECK(wm <= 0.51 * LSB16);
    CHECK(wd <= 0.51 * LSB16);
    CHECK(wr <= 0.51 * LSB16);
    CHECK(w15 <= 0.5 / 32768);
    CHECK(wmq <= 0.51 * LSB16);
    CHECK(w30 <= 0.51 * LSB30);
    CHECK_EQ_INT(q15_mul(Q15_MIN, Q15_MIN), Q15_MAX);
    CHECK_EQ_INT(q30_mul(Q30_MIN, Q30_MIN), Q30_MAX);
}

TEST(integer_square_roots_exact)
{
    int bad = 0;
    for (uint32_t r = 0; r < 65536 && !bad; r++) {
        uint32_t sq = r * r;
        if (avb_isqrt32(sq) != r) bad = 1;
        if (r && avb_isqrt32(sq - 1) != r - 1) bad = 2;
        if (r < 65535 && avb_isqrt32(sq + 2 * r) != r) bad = 3;
        if (bad) NOTE("isqrt32 fails near %u^2 (case %d)", r, bad);
    }
    CHECK(!bad);
    CHECK_EQ_INT(avb_isqrt32(UINT32_MAX), 65535);
    CHECK_EQ_INT(avb_isqrt64(UINT64_MAX), 4294967295u);
    CHECK_EQ_INT(avb_isqrt64(0), 0);
    for (int i = 0; i < N_RANDOM && !bad; i++) {
        uint64_t n = rnd64() >> (rnd64() % 64);
        uint64_t r = avb_isqrt64(n);
        /* r^2 <= n < (r+1)^2 = r^2 + 2r + 1, written without overflow */
        if (r * r > n || n - r * r > 2 * r) { bad = 1; NOTE("isqrt64(%llu) = %llu", (unsigned long long)n, (unsigned long long)r); }
        uint32_t m = (uint32_t)n, s = avb_isqrt32(m);
        if ((uint64_t)s * s > m || m - (uint64_t)s * s > 2ull * s) { bad = 1; NOTE("isqrt32(%u) = %u", m, s); }
        uint64_t q = rnd64() >> 32; /* exact squares and their neighbours */
        if (avb_isqrt64(q * q) != q || (q && avb_isqrt64(q * q - 1) != q - 1)) { bad = 1; NOTE("isqrt64 near %llu^2", (unsigned long long)q); }
    }
    CHECK(!bad);
}

TEST(q16_sqrt_against_double)
{
    CHECK_EQ_INT(q16_sqrt(0), 0);
    CHECK_EQ_INT(q16_sqrt(-5), 0);
    CHECK_EQ_INT(q16_sqrt(1), 256);
    CHECK_EQ_INT(q16_sqrt(4 * Q16_ONE), 2 * Q16_ONE);
    CHECK_EQ_INT(q16_sqrt(Q16_MAX), 11863283); /* sqrt(32768) * 65536 = 11863283.2 */
    double worst = 0;
    for (int i = 0; i < N_RANDOM; i++) {
        q16_t x = rnd_i32();
        if (x < 0) x = -(x + 1);
        double e = fabs(q16_to_double(q16_sqrt(x)) - sqrt(q16_to_double(x)));
        if (e > worst) worst = e;
    }
    NOTE("q16_sqrt max error %.4f LSB", worst / LSB16);
    CHECK(worst <= 0.5 * LSB16 + 1e-12);
}

TEST(sin_cos_against_double)
{
    CHECK_EQ_INT(q16_sin(0), 0);
    CHECK_EQ_INT(q16_cos(0), Q16_ONE);
    CHECK_EQ_INT(q16_sin(Q16_HALF_PI), Q16_ONE);
    CHECK_NEAR(q16_cos(Q16_PI), -Q16_ONE, 1);
    CHECK_NEAR(q16_sin(q16_from_double(M_PI / 6)), 32768, 1);
    double ws = 0, wc = 0, w30 = 0;
    for (int i = 0; i < N_RANDOM; i++) {
        q16_t a = (i & 1) ? rnd_i32() : (q16_t)(rnd64() % (2 * 411775)) - 411775; /* full range, and +-2pi */
        double da = q16_to_double(a);
        double es = fabs(q16_to_double(q16_sin(a)) - sin(da)), ec = fabs(q16_to_double(q16_cos(a)) - cos(da));
        if (es > ws) ws = es;
        if (ec > wc) wc = ec;
        q30_t s, c;
        q30_sincos(a, &s, &c);
        double e = fmax(fabs(q30_to_double(s) - sin(da)), fabs(q30_to_double(c) - cos(da)));
        if (e > w30) w30 = e;
    }
    NOTE("sin max error %.3f LSB16, cos %.3f LSB16, q30_sincos %.1f LSB30 (%.2g)", ws / LSB16, wc / LSB16, w30 / LSB30, w30);
    CHECK(ws <= LSB16);
    CHECK(wc <= LSB16);
    CHECK(w30 <= 4 * LSB30);
}

TEST(atan2_against_double)
{
    CHECK_EQ_INT(q16_atan2(0, 0), 0);
    CHECK_EQ_INT(q16_atan2(0, 5), 0);
    CHECK_EQ_INT(q16_atan2(0, -5), Q16_PI);
    CHECK_EQ_INT(q16_atan2(7, 0), Q16_HALF_PI);
    CHECK_EQ_INT(q16_atan2(-7, 0), -Q16_HALF_PI);
    CHECK_EQ_INT(q16_atan2(INT32_MIN, 0), -Q16_HALF_PI);
    CHECK_EQ_INT(q16_atan2(0, INT32_MIN), Q16_PI);
    CHECK_EQ_INT(q16_atan2(INT32_MIN, INT32_MIN), q16_from_double(-3 * M_PI / 4));
    CHECK_EQ_INT(q16_atan2(INT32_MAX, INT32_MAX), q16_from_double(M_PI / 4));
    double worst = 0;
    for (int i = 0; i < N_RANDOM; i++) {
        int32_t y = rnd_i32(), x = rnd_i32();
        double ref = atan2((double)y, (double)x);
        double e = fabs(q16_to_double(q16_atan2(y, x)) - ref);
        if (e > worst) { worst = e; if (e > LSB16) NOTE("atan2(%d, %d) off by %g", y, x, e); }
    }
    NOTE("atan2 max error %.3g rad (%.3f LSB16)", worst, worst / LSB16);
    CHECK(worst <= LSB16);
}

TEST(clamp)
{
    CHECK_EQ_INT(q16_clamp(5, -3, 3), 3);
    CHECK_EQ_INT(q16_clamp(-5, -3, 3), -3);
    CHECK_EQ_INT(q16_clamp(1, -3, 3), 1);
    CHECK_EQ_INT(q15_clamp(-1, 0, Q15_MAX), 0);
    CHECK_EQ_INT(avb_clamp_i32(INT32_MIN, INT32_MIN + 1, 0), INT32_MIN + 1);
}

int main(void)
{
    RUN(worked_examples_from_header);
    RUN(rounding_is_symmetric_ties_away_from_zero);
    RUN(conversions_saturate_and_round);
    RUN(add_sub_saturate);
    RUN(mul_div_recip_against_double);
    RUN(integer_square_roots_exact);
    RUN(q16_sqrt_against_double);
    RUN(sin_cos_against_double);
    RUN(atan2_against_double);
    RUN(clamp);
    return test_summary();
}
