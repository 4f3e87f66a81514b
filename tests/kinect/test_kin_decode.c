/* SPDX-License-Identifier: Apache-2.0 */
/* test_kin_decode.c — the one-pass decoders (kin_decode.h), vector and scalar, against the
 * step-by-step reference (kin_unpack11 + damaged rows + kin_depth_to_mm + kin_depth_register;
 * kin_bayer_to_rgb + luma / (R+G+B)/3 of it), bit for bit: synthetic frames over every raw value,
 * damaged rows (first, last, runs), all the output combinations, odd sizes of Bayer frames, and
 * the real webnect frames when ../shared/data is there. Every kernel set this build and CPU offer
 * (kin_decode_select: the build's own, SSE2 on x86-64 or NEON on aarch64, and the run-time AVX2
 * one) goes through the vector tests in turn. Built twice: as the build targets and, in tests/simd,
 * with -mavx2 (the build's own set is then the AVX2 one). */
#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "../support/test.h"
#include "../support/webnect.h"
#include "capture/cap_frames.h"
#include "capture/cap_synth.h"
#include "core/log.h"
#include "kinect/kin_decode.h"
#include "kinect/kin_unpack.h"

#define N (640 * 480)
static _Alignas(64) uint8_t mem[8 << 20];
static struct kin_reg reg;
static uint8_t packed[CAP_DEPTH_FRAME_BYTES];
static uint16_t px[N], ref_raw[N], ref_mm[N], ref_reg[N], raw[N], mm[N], regd[N];

static void setup_reg(void)
{
    static int done;
    if (done) return;
    struct avb_arena a;
    avb_arena_init(&a, "t", mem, sizeof mem);
    struct kin_calib c;
    const struct cap_kinect_calib *s = &cap_kinect_1414_calib;
    kin_calib_from_values(&c, s->zero_plane, s->reg, s->pad, s->const_shift);
    if (kin_reg_init(&reg, &c, &a) == 0) done = 1;
}

/* The reference: what preprocess did before the fused decoder. */
static void reference(const uint8_t *in, const struct kin_frame_info *info)
{
    kin_unpack11(in, CAP_DEPTH_FRAME_BYTES, ref_raw, N);
    if (info && info->damaged)
        for (unsigned y = 0; y < 480; y++)
            if (kin_row_damaged(info, y))
                for (int x = 0; x < 640; x++) ref_raw[y * 640 + x] = KIN_RAW_NONE;
    kin_depth_to_mm(&reg, ref_raw, ref_mm, N);
    kin_depth_register(&reg, ref_raw, ref_reg);
}

typedef int (*depth_fn)(const struct kin_reg *, const uint8_t *, size_t, const struct kin_frame_info *, uint16_t *,
                        uint16_t *, uint16_t *);

/* Every output combination of one decoder against the reference; returns the number of mismatches. */
static int check_depth(depth_fn fn, const uint8_t *in, const struct kin_frame_info *info)
{
    int bad = 0;
    for (int mask = 0; mask < 8; mask++) {
        memset(raw, 0xAB, sizeof raw); memset(mm, 0xAB, sizeof mm); memset(regd, 0xAB, sizeof regd);
        int r = fn(&reg, in, CAP_DEPTH_FRAME_BYTES, info, mask & 1 ? raw : NULL, mask & 2 ? mm : NULL,
                   mask & 4 ? regd : NULL);
        if (r) return 1000;
        if ((mask & 1) && memcmp(raw, ref_raw, sizeof raw)) bad++;
        if ((mask & 2) && memcmp(mm, ref_mm, sizeof mm)) bad++;
        if ((mask & 4) && memcmp(regd, ref_reg, sizeof regd)) bad++;
    }
    return bad;
}

TEST(depth_every_raw_value_and_damage)
{
    setup_reg();
    unsigned seed = 11;
    for (int round = 0; round < 4; round++) {
        for (int i = 0; i < N; i++) {
            seed = seed * 1103515245u + 12345u;
            /* round 0: every raw value 0..2047 in turn; then random over all, then a face-like range */
            px[i] = round == 0 ? (uint16_t)(i % 2048) : round == 1 ? (uint16_t)((seed >> 16) & 0x7FF)
                                                                   : (uint16_t)(600 + (seed >> 16) % 500);
        }
        cap_depth_pack11(px, packed);
        struct kin_frame_info info = { 0 };
        if (round >= 2) {
            info.damaged = 1;
            const unsigned rows[] = { 0, 1, 63, 64, 65, 200, 201, 202, 479 };
            for (unsigned k = 0; k < sizeof rows / sizeof rows[0]; k++)
                info.row_bitmap[rows[k] >> 6] |= 1ull << (rows[k] & 63);
            if (round == 3) /* a lost span is zero-filled by the driver: the decoder must not care */
                memset(packed + 200 * KIN_DEPTH11_ROW_BYTES, 0, 3 * KIN_DEPTH11_ROW_BYTES);
        }
        reference(packed, &info);
        CHECK_EQ_INT(check_depth(kin_depth_decode, packed, &info), 0);
        CHECK_EQ_INT(check_depth(kin_depth_decode_scalar, packed, &info), 0);
        if (round == 0) { /* NULL info = undamaged */
            CHECK_EQ_INT(check_depth(kin_depth_decode, packed, NULL), 0);
        }
    }
    int nz = 0;
    for (int i = 0; i < N; i++) nz += ref_reg[i] != 0;
    CHECK(nz > N / 4); /* the comparison covers a registered image, not an empty one */
    NOTE("decoder: %s", kin_decode_simd_name());
}

/* The per-packet unpack of the state machine's unpacked delivery: every group count 1..240 (a
 * packet holds 158-159), from a buffer of exactly 11 n bytes at every alignment, against the
 * reference unpacker; the words after the output stay untouched. */
TEST(unpack_groups_every_count)
{
    static uint8_t in[11 * 240 + 16];
    static uint16_t got[8 * 240 + 8], want[8 * 240 + 8];
    unsigned seed = 5;
    int bad = 0;
    for (int n = 1; n <= 240; n++)
        for (int a = 0; a < 4; a++) {
            uint8_t *src = in + sizeof in - 11 * (size_t)n - (size_t)a; /* ends a bytes before the buffer's end */
            for (int i = 0; i < 11 * n; i++) { seed = seed * 1103515245u + 12345u; src[i] = (uint8_t)(seed >> 16); }
            memset(got, 0xCD, sizeof got);
            kin_unpack11_groups(src, want, (size_t)n);
            kin_depth_unpack_groups(src, got, n);
            bad += memcmp(got, want, sizeof(uint16_t) * 8 * (size_t)n) != 0 || got[8 * n] != 0xCDCD;
        }
    CHECK_EQ_INT(bad, 0);
    kin_depth_unpack_groups(in, got, 0); /* nothing */
}

TEST(depth_argument_errors)
{
    setup_reg();
    CHECK_EQ_INT(kin_depth_decode(&reg, packed, CAP_DEPTH_FRAME_BYTES - 1, NULL, raw, NULL, NULL), -EINVAL);
    CHECK_EQ_INT(kin_depth_decode(NULL, packed, CAP_DEPTH_FRAME_BYTES, NULL, raw, mm, NULL), -EINVAL);
    CHECK_EQ_INT(kin_depth_decode(NULL, packed, CAP_DEPTH_FRAME_BYTES, NULL, raw, NULL, NULL), 0);
    static uint8_t g8[16];
    CHECK_EQ_INT(kin_bayer_decode(packed, 3, 4, NULL, g8, NULL), -EINVAL);
}

static int check_bayer(const uint8_t *in, int w, int h)
{
    size_t n = (size_t)w * h;
    uint8_t *rgb_ref = malloc(3 * n), *rgb = malloc(3 * n), *l = malloc(n), *a = malloc(n), *l_ref = malloc(n), *a_ref = malloc(n);
    int bad = 0;
    kin_bayer_to_rgb(in, rgb_ref, w, h);
    for (size_t i = 0; i < n; i++) {
        const uint8_t *p = rgb_ref + 3 * i;
        l_ref[i] = (uint8_t)((77 * p[0] + 150 * p[1] + 29 * p[2] + 128) >> 8);
        a_ref[i] = (uint8_t)((p[0] + p[1] + p[2]) / 3);
    }
    int (*fns[2])(const uint8_t *, int, int, uint8_t *, uint8_t *, uint8_t *) = { kin_bayer_decode, kin_bayer_decode_scalar };
    for (int k = 0; k < 2; k++)
        for (int mask = 1; mask < 8; mask++) {
            memset(rgb, 0x5A, 3 * n); memset(l, 0x5A, n); memset(a, 0x5A, n);
            if (fns[k](in, w, h, mask & 1 ? rgb : NULL, mask & 2 ? l : NULL, mask & 4 ? a : NULL)) { bad += 1000; continue; }
            if ((mask & 1) && memcmp(rgb, rgb_ref, 3 * n)) bad++;
            if ((mask & 2) && memcmp(l, l_ref, n)) bad++;
            if ((mask & 4) && memcmp(a, a_ref, n)) bad++;
        }
    /* the kiosk's grey matches kin_bayer_to_grey too */
    kin_bayer_to_grey(in, l_ref, w, h);
    kin_bayer_decode(in, w, h, NULL, l, NULL);
    bad += memcmp(l, l_ref, n) != 0;
    free(rgb_ref); free(rgb); free(l); free(a); free(l_ref); free(a_ref);
    return bad;
}

TEST(bayer_synthetic_all_sizes)
{
    static uint8_t b[N];
    unsigned seed = 5;
    for (int i = 0; i < N; i++) { seed = seed * 1103515245u + 12345u; b[i] = (uint8_t)(seed >> 20); }
    /* extremes: 0/255 neighbours (every average and the luma/avg sums at their bounds) */
    for (int i = 0; i < 640 * 8; i++) b[i] = (i / 3) & 1 ? 255 : 0;
    for (int i = 640 * 8; i < 640 * 16; i++) b[i] = 255;
    const int sizes[][2] = { { 640, 480 }, { 2, 2 }, { 4, 4 }, { 18, 6 }, { 20, 4 }, { 34, 8 }, { 36, 10 }, { 50, 2 }, { 322, 12 } };
    for (unsigned k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
        int bad = check_bayer(b, sizes[k][0], sizes[k][1]);
        if (bad) NOTE("%dx%d: %d mismatches", sizes[k][0], sizes[k][1], bad);
        CHECK_EQ_INT(bad, 0);
    }
}

TEST(real_frames)
{
    const char *dir = test_shared_data();
    if (!dir) SKIP("../shared/data absent");
    uint8_t *d = test_webnect_read(dir, "depth.11bit.raw", CAP_DEPTH_FRAME_BYTES);
    uint8_t *b = test_webnect_read(dir, "bayer.raw", N);
    if (!d || !b) { free(d); free(b); SKIP("kinect/webnect/depth.11bit.raw or bayer.raw missing"); }
    setup_reg();
    reference(d, NULL);
    CHECK_EQ_INT(check_depth(kin_depth_decode, d, NULL), 0);
    CHECK_EQ_INT(check_depth(kin_depth_decode_scalar, d, NULL), 0);
    /* the same frame with rows lost */
    struct kin_frame_info info = { 0 };
    info.damaged = 1;
    for (unsigned y = 300; y < 312; y++) info.row_bitmap[y >> 6] |= 1ull << (y & 63);
    memset(d + 300 * KIN_DEPTH11_ROW_BYTES, 0, 12 * KIN_DEPTH11_ROW_BYTES);
    reference(d, &info);
    CHECK_EQ_INT(check_depth(kin_depth_decode, d, &info), 0);
    CHECK_EQ_INT(check_bayer(b, 640, 480), 0);
    free(d);
    free(b);
}

TEST(kernel_selection)
{
    CHECK_EQ_INT(kin_decode_select("no-such-set"), -ENOTSUP);
    CHECK_EQ_INT(kin_decode_select("auto"), 0);
    const char *best = kin_decode_simd_name();
    CHECK_EQ_INT(kin_decode_select(best), 0);
    CHECK(!strcmp(kin_decode_simd_name(), best));
    CHECK_EQ_INT(kin_decode_select(NULL), 0);
}

int main(void)
{
    avb_log_set_level(AVB_LOG_ERROR - 1);
    RUN(kernel_selection);
    static const char *const sets[] = { "avx2", "sse4.1", "sse2", "neon", "scalar" };
    int runs = 0;
    for (unsigned k = 0; k < sizeof sets / sizeof sets[0]; k++) {
        if (kin_decode_select(sets[k])) continue;
        NOTE("kernels %s", sets[k]);
        runs++;
        RUN(depth_every_raw_value_and_damage);
        RUN(unpack_groups_every_count);
        RUN(bayer_synthetic_all_sizes);
        RUN(real_frames);
    }
    kin_decode_select("auto");
    if (!runs) { /* the build's own set is "scalar" (AVB_SIMD_OFF) or unnamed above */
        RUN(depth_every_raw_value_and_damage);
        RUN(bayer_synthetic_all_sizes);
        RUN(real_frames);
    }
    RUN(depth_argument_errors);
    return test_summary();
}
