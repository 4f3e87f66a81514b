/* SPDX-License-Identifier: Apache-2.0 */
/* test_kin_unpack.c — unpackers against hand-decoded bytes, a bit-writer reference and real frames. */
#include <errno.h>
#include <stdint.h>
#include <stdlib.h>

#include "../support/test.h"
#include "../support/webnect.h"
#include "core/log.h"
#include "kinect/kin_unpack.h"

/* Reference packer: writes values MSB-first, bit by bit (independent of the unpacker). */
static void pack_bits(const uint16_t *v, size_t n, unsigned bits, uint8_t *out)
{
    size_t bit = 0;
    memset(out, 0, (n * bits + 7) / 8);
    for (size_t i = 0; i < n; i++)
        for (int b = (int)bits - 1; b >= 0; b--, bit++)
            if (v[i] >> b & 1) out[bit / 8] |= (uint8_t)(0x80 >> (bit % 8));
}

TEST(unpack11_hand_decoded)
{
    uint16_t out[8];
    uint8_t ones[11];
    memset(ones, 0xFF, sizeof ones);
    CHECK_EQ_INT(kin_unpack11(ones, 11, out, 8), 0);
    for (int i = 0; i < 8; i++) CHECK_EQ_INT(out[i], 0x7FF);
    /* byte 0 = 0x80: pixel 0 is 1000 0000 000 = 0x400, the rest 0 */
    uint8_t a[11] = { 0x80 };
    kin_unpack11(a, 11, out, 8);
    CHECK_EQ_INT(out[0], 0x400);
    CHECK_EQ_INT(out[1], 0);
    /* byte 1 = 0x10 = 000|10000: pixel 0 = 0, pixel 1 = 10000 000000 = 0x400 */
    uint8_t b[11] = { 0x00, 0x10 };
    kin_unpack11(b, 11, out, 8);
    CHECK_EQ_INT(out[0], 0);
    CHECK_EQ_INT(out[1], 0x400);
    /* last byte = 0x01: pixel 7 = 1 */
    uint8_t c[11] = { 0 };
    c[10] = 0x01;
    kin_unpack11(c, 11, out, 8);
    CHECK_EQ_INT(out[7], 1);
    CHECK_EQ_INT(out[6], 0);
    /* byte 4 = 0x80 is the lowest bit of pixel 2 (bits 22..32 = bytes 2,3 and top bit of 4) */
    uint8_t d[11] = { 0 };
    d[4] = 0x80;
    kin_unpack11(d, 11, out, 8);
    CHECK_EQ_INT(out[2], 1);
    CHECK_EQ_INT(out[3], 0);
}

TEST(unpack11_matches_bit_writer)
{
    enum { N = 8 * 500 };
    static uint16_t v[N], out[N];
    static uint8_t packed[N * 11 / 8];
    srand(7);
    for (int i = 0; i < N; i++) v[i] = (uint16_t)(rand() & 0x7FF);
    pack_bits(v, N, 11, packed);
    CHECK_EQ_INT(kin_unpack11(packed, sizeof packed, out, N), 0);
    int bad = 0;
    for (int i = 0; i < N; i++) bad += out[i] != v[i];
    CHECK_EQ_INT(bad, 0);
    CHECK_EQ_INT(kin_unpack11(packed, sizeof packed - 1, out, N), -EINVAL); /* input too short */
    CHECK_EQ_INT(kin_unpack11(packed, sizeof packed, out, N - 3), -EINVAL); /* not a multiple of 8 */
}

TEST(unpack10_and_ir8)
{
    uint16_t out[4];
    uint8_t a[5] = { 0xFF, 0xC0, 0, 0, 0 };
    kin_unpack10(a, 5, out, 4);
    CHECK_EQ_INT(out[0], 0x3FF);
    CHECK_EQ_INT(out[1], 0);
    uint8_t b[5] = { 0x00, 0x20, 0, 0, 0x01 }; /* 00|100000 0000..: pixel 1 = 0x200, pixel 3 = 1 */
    kin_unpack10(b, 5, out, 4);
    CHECK_EQ_INT(out[0], 0);
    CHECK_EQ_INT(out[1], 0x200);
    CHECK_EQ_INT(out[3], 1);
    enum { N = 4 * 700 };
    static uint16_t v[N], o[N];
    static uint8_t packed[N * 10 / 8], o8[N];
    srand(11);
    for (int i = 0; i < N; i++) v[i] = (uint16_t)(rand() & 0x3FF);
    pack_bits(v, N, 10, packed);
    CHECK_EQ_INT(kin_unpack10(packed, sizeof packed, o, N), 0);
    CHECK_EQ_INT(kin_ir10_to_8(packed, sizeof packed, o8, N), 0);
    int bad = 0, bad8 = 0;
    for (int i = 0; i < N; i++) { bad += o[i] != v[i]; bad8 += o8[i] != (v[i] >> 2); }
    CHECK_EQ_INT(bad, 0);
    CHECK_EQ_INT(bad8, 0);
}

TEST(bayer_rgb_hand_decoded)
{
    static const uint8_t in[16] = { 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130, 140, 150, 160 };
    uint8_t rgb[48], grey[16];
    CHECK_EQ_INT(kin_bayer_to_rgb(in, rgb, 4, 4), 0);
    /* (0,0) G on the R row: r = (R right, mirrored) 20, g = 10, b = (row 1 mirrored) 50 */
    CHECK(rgb[0] == 20 && rgb[1] == 10 && rgb[2] == 50);
    /* (1,0) R: r = 20, g = (hs 20 + vs 60) / 2 = 40, b = (50 + 70) / 2 = 60 */
    CHECK(rgb[3] == 20 && rgb[4] == 40 && rgb[5] == 60);
    /* (0,1) B: r = avg of (20+100)/2 twice = 60, g = ((60+60)/2 + (10+90)/2) / 2 = 55, b = 50 */
    CHECK(rgb[12] == 60 && rgb[13] == 55 && rgb[14] == 50);
    /* (3,3) G on the B row, bottom-right corner: r = (120+120)/2, g = 160, b = (150+150)/2 */
    CHECK(rgb[45] == 120 && rgb[46] == 160 && rgb[47] == 150);
    CHECK_EQ_INT(kin_bayer_to_grey(in, grey, 4, 4), 0);
    CHECK_EQ_INT(grey[1], (77 * 20 + 150 * 40 + 29 * 60 + 128) >> 8); /* 36 */
    CHECK_EQ_INT(kin_bayer_to_rgb(in, rgb, 3, 4), -EINVAL);
}

TEST(real_depth_frame)
{
    const char *dir = test_shared_data();
    if (!dir) SKIP("../shared/data absent");
    uint8_t *raw = test_webnect_read(dir, "depth.11bit.raw", 422400);
    if (!raw) SKIP("kinect/webnect/depth.11bit.raw missing or wrong size");
    static uint16_t d[640 * 480];
    CHECK_EQ_INT(kin_unpack11(raw, 422400, d, 640 * 480), 0);
    struct test_depth_span sp = test_depth11_span(d, 640 * 480);
    CHECK_EQ_INT(sp.lo, 812);
    /* the data README says 812..1046; an independent bit-string decode (python int.from_bytes) and
     * the re-pack below both give 1018 as the largest value, so 1046 there is a typo */
    CHECK_EQ_INT(sp.hi, 1018);
    CHECK_EQ_INT(sp.none, 20258);
    /* the bit-writer re-packs it to the same bytes */
    static uint8_t again[422400];
    pack_bits(d, 640 * 480, 11, again);
    CHECK(memcmp(again, raw, sizeof again) == 0);
    free(raw);
}

TEST(real_ir_frame)
{
    const char *dir = test_shared_data();
    if (!dir) SKIP("../shared/data absent");
    uint8_t *raw = test_webnect_read(dir, "infrared.10bit.raw", 390400);
    if (!raw) SKIP("kinect/webnect/infrared.10bit.raw missing or wrong size");
    static uint16_t v[640 * 488];
    static uint8_t v8[640 * 488], again[390400];
    CHECK_EQ_INT(kin_unpack10(raw, 390400, v, 640 * 488), 0);
    CHECK_EQ_INT(kin_ir10_to_8(raw, 390400, v8, 640 * 488), 0);
    int bad = 0, maxv = 0;
    long sum = 0;
    for (int i = 0; i < 640 * 488; i++) {
        bad += v8[i] != (v[i] >> 2);
        if (v[i] > maxv) maxv = v[i];
        sum += v[i];
    }
    CHECK_EQ_INT(bad, 0);
    CHECK(maxv <= 1023 && maxv > 100); /* a lit scene, not all zero */
    NOTE("IR: max %d, mean %.1f", maxv, (double)sum / (640 * 488));
    pack_bits(v, 640 * 488, 10, again);
    CHECK(memcmp(again, raw, sizeof again) == 0);
    free(raw);
}

TEST(real_bayer_frame_remosaic_is_identity)
{
    const char *dir = test_shared_data();
    if (!dir) SKIP("../shared/data absent");
    uint8_t *raw = test_webnect_read(dir, "bayer.raw", 307200);
    if (!raw) SKIP("kinect/webnect/bayer.raw missing or wrong size");
    static uint8_t rgb[640 * 480 * 3], grey[640 * 480];
    CHECK_EQ_INT(kin_bayer_to_rgb(raw, rgb, 640, 480), 0);
    int bad = 0;
    for (int y = 0; y < 480; y++)
        for (int x = 0; x < 640; x++) {
            int ch = (y & 1) == 0 ? ((x & 1) ? 0 : 1) : ((x & 1) ? 1 : 2); /* GRBG site colour */
            bad += rgb[(y * 640 + x) * 3 + ch] != raw[y * 640 + x];
        }
    CHECK_EQ_INT(bad, 0);
    CHECK_EQ_INT(kin_bayer_to_grey(raw, grey, 640, 480), 0);
    int i = 240 * 640 + 320;
    CHECK_EQ_INT(grey[i], (77 * rgb[3 * i] + 150 * rgb[3 * i + 1] + 29 * rgb[3 * i + 2] + 128) >> 8);
    free(raw);
}

int main(void)
{
    avb_log_set_level(AVB_LOG_ERROR - 1);
    RUN(unpack11_hand_decoded);
    RUN(unpack11_matches_bit_writer);
    RUN(unpack10_and_ir8);
    RUN(bayer_rgb_hand_decoded);
    RUN(real_depth_frame);
    RUN(real_ir_frame);
    RUN(real_bayer_frame_remosaic_is_identity);
    return test_summary();
}
