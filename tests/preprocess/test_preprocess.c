/* SPDX-License-Identifier: Apache-2.0 */
/* test_preprocess.c — the preprocess stage against the driver's own converters, and damage. */
#include "../support/test.h"
#include <errno.h>
#include "preprocess/preprocess.h"
#include "kinect/kin_unpack.h"
#include "capture/cap_frames.h"
#include "capture/cap_synth.h"

static _Alignas(64) uint8_t mem[16 << 20];
static uint8_t packed[CAP_DEPTH_FRAME_BYTES], bayer[640 * 480], grey_ref[640 * 480];
static uint16_t px[640 * 480], mm_ref[640 * 480], reg_ref[640 * 480];

static void calib(struct kin_calib *c)
{
    const struct cap_kinect_calib *s = &cap_kinect_1414_calib;
    kin_calib_from_values(c, s->zero_plane, s->reg, s->pad, s->const_shift);
}

static struct kin_frame frame_of(const uint8_t *data, uint32_t bytes, enum kin_mode_id m, struct kin_frame_info *info)
{
    struct kin_frame f = { data, bytes, info, kin_mode_get(m), 0 };
    return f;
}

TEST(depth_and_video_match_the_driver_converters)
{
    struct avb_arena a;
    avb_arena_init(&a, "t", mem, sizeof mem);
    struct kin_calib c;
    calib(&c);
    static struct kin_reg reg;
    CHECK_EQ_INT(kin_reg_init(&reg, &c, &a), 0);
    struct pre_ctx p;
    CHECK_EQ_INT(pre_init(&p, &reg, PRE_OUT_RAW | PRE_OUT_MM | PRE_OUT_RGB, &a), 0);
    unsigned seed = 1;
    for (int i = 0; i < 640 * 480; i++) { seed = seed * 1103515245u + 12345u; px[i] = (uint16_t)(500 + (seed >> 16) % 700); }
    px[7] = 2047;
    cap_depth_pack11(px, packed);
    for (int i = 0; i < 640 * 480; i++) { seed = seed * 1103515245u + 12345u; bayer[i] = (uint8_t)(seed >> 20); }
    struct kin_frame_info info = { 0 };
    info.timestamp = 1234;
    struct kin_frame fd = frame_of(packed, sizeof packed, KIN_DEPTH_11BIT, &info);
    CHECK_EQ_INT(pre_depth_frame(&p, &fd), 0);
    CHECK(!memcmp(p.depth.raw, px, sizeof px));
    kin_depth_to_mm(&reg, px, mm_ref, 640 * 480);
    kin_depth_register(&reg, px, reg_ref);
    CHECK(!memcmp(p.depth.mm, mm_ref, sizeof mm_ref));
    CHECK(!memcmp(p.depth.reg_mm, reg_ref, sizeof reg_ref));
    CHECK_EQ_INT(p.depth.mm[7], 0);
    CHECK_EQ_INT(p.depth.timestamp, 1234);
    struct kin_frame fv = frame_of(bayer, sizeof bayer, KIN_VIDEO_BAYER, &info);
    CHECK_EQ_INT(pre_video_frame(&p, &fv), 0);
    kin_bayer_to_grey(bayer, grey_ref, 640, 480);
    CHECK(!memcmp(p.video.grey, grey_ref, sizeof grey_ref));
    int bad_avg = 0;
    for (int i = 0; i < 640 * 480; i++) {
        const uint8_t *px3 = p.video.rgb + 3 * i;
        if (p.video.grey_avg[i] != (px3[0] + px3[1] + px3[2]) / 3) bad_avg++;
    }
    CHECK_EQ_INT(bad_avg, 0);
    CHECK(p.video.grey_avg[1000] != p.video.grey[1000] || p.video.grey_avg[2000] != p.video.grey[2000]);
    static uint8_t rgb_ref[640 * 480 * 3];
    kin_bayer_to_rgb(bayer, rgb_ref, 640, 480);
    CHECK(!memcmp(p.video.rgb, rgb_ref, sizeof rgb_ref));
    CHECK(pre_video_rgb(&p) == p.video.rgb);
}

/* Only the images the stages read, unless asked: no raw, no unregistered mm, no RGB; the lazy RGB
 * of the newest frame is the same bytes as the eager one; the arena figure covers what is carved. */
TEST(outputs_are_made_only_when_asked_for)
{
    struct avb_arena a;
    avb_arena_init(&a, "t", mem, sizeof mem);
    struct kin_calib c;
    calib(&c);
    static struct kin_reg reg;
    CHECK_EQ_INT(kin_reg_init(&reg, &c, &a), 0);
    size_t before = a.used;
    struct pre_ctx p;
    CHECK_EQ_INT(pre_init(&p, &reg, 0, &a), 0);
    CHECK(a.used - before <= pre_arena_bytes(1, 0));
    CHECK(p.depth.raw == NULL && p.depth.mm == NULL && p.video.rgb == NULL && p.depth.reg_mm != NULL);
    unsigned seed = 7;
    for (int i = 0; i < 640 * 480; i++) { seed = seed * 1103515245u + 12345u; px[i] = (uint16_t)(450 + (seed >> 16) % 900); }
    cap_depth_pack11(px, packed);
    struct kin_frame_info info = { 0 };
    struct kin_frame fd = frame_of(packed, sizeof packed, KIN_DEPTH_11BIT, &info);
    CHECK_EQ_INT(pre_depth_frame(&p, &fd), 0);
    kin_depth_register(&reg, px, reg_ref);
    CHECK(!memcmp(p.depth.reg_mm, reg_ref, sizeof reg_ref));
    for (int i = 0; i < 640 * 480; i++) { seed = seed * 1103515245u + 12345u; bayer[i] = (uint8_t)(seed >> 20); }
    struct kin_frame fv = frame_of(bayer, sizeof bayer, KIN_VIDEO_BAYER, &info);
    CHECK_EQ_INT(pre_video_frame(&p, &fv), 0);
    CHECK(pre_video_rgb(&p) == NULL);
    kin_bayer_to_grey(bayer, grey_ref, 640, 480);
    CHECK(!memcmp(p.video.grey, grey_ref, sizeof grey_ref));

    before = a.used;
    struct pre_ctx q;
    CHECK_EQ_INT(pre_init(&q, &reg, PRE_OUT_RGB_LAZY, &a), 0);
    CHECK(a.used - before <= pre_arena_bytes(1, PRE_OUT_RGB_LAZY));
    CHECK(pre_video_rgb(&q) == NULL); /* no frame yet */
    CHECK_EQ_INT(pre_video_frame(&q, &fv), 0);
    static uint8_t rgb_ref[640 * 480 * 3];
    kin_bayer_to_rgb(bayer, rgb_ref, 640, 480);
    memset(bayer, 0, sizeof bayer); /* the driver's slot is reused: the kept copy must be used */
    const uint8_t *rgb = pre_video_rgb(&q);
    CHECK(rgb != NULL && !memcmp(rgb, rgb_ref, sizeof rgb_ref));
}

TEST(damaged_rows_read_no_reading)
{
    struct avb_arena a;
    avb_arena_init(&a, "t", mem, sizeof mem);
    struct pre_ctx p;
    CHECK_EQ_INT(pre_init(&p, NULL, PRE_OUT_RAW | PRE_OUT_MM, &a), 0);
    for (int i = 0; i < 640 * 480; i++) px[i] = 900;
    cap_depth_pack11(px, packed);
    struct kin_frame_info info = { 0 };
    info.damaged = 1;
    info.damaged_rows = 2;
    info.row_bitmap[100 >> 6] |= 1ull << (100 & 63);
    info.row_bitmap[101 >> 6] |= 1ull << (101 & 63);
    struct kin_frame fd = frame_of(packed, sizeof packed, KIN_DEPTH_11BIT, &info);
    CHECK_EQ_INT(pre_depth_frame(&p, &fd), 0);
    CHECK_EQ_INT(p.depth.raw[99 * 640 + 5], 900);
    CHECK_EQ_INT(p.depth.raw[100 * 640 + 5], 2047);
    CHECK_EQ_INT(p.depth.raw[101 * 640 + 639], 2047);
    CHECK_EQ_INT(p.depth.raw[102 * 640], 900);
    CHECK_EQ_INT(p.depth.damaged_rows, 2);
    CHECK(p.depth.mm == NULL);
}

/* A lost video span: its rows (one more each side: the demosaic reads neighbours) are marked and
 * hold the nearest good row above; the top rows take the first good row below. */
TEST(damaged_video_rows_are_marked_and_filled)
{
    struct avb_arena a;
    avb_arena_init(&a, "t", mem, sizeof mem);
    struct pre_ctx p;
    CHECK_EQ_INT(pre_init(&p, NULL, 0, &a), 0);
    for (int y = 0; y < 480; y++) memset(bayer + y * 640, 40 + (y % 150), 640);
    struct kin_frame_info info = { 0 };
    struct kin_frame fv = frame_of(bayer, sizeof bayer, KIN_VIDEO_BAYER, &info);
    CHECK_EQ_INT(pre_video_frame(&p, &fv), 0);
    CHECK_EQ_INT(p.video.bad_rows_any, 0);
    CHECK_EQ_INT(p.video.bad_rows[1], 0);
    memcpy(grey_ref, p.video.grey, sizeof grey_ref);
    info.damaged = 1;
    info.damaged_rows = 3;
    for (int r = 0; r < 3; r++) info.row_bitmap[(200 + r) >> 6] |= 1ull << ((200 + r) & 63);
    info.row_bitmap[0] |= 1;
    memset(bayer + 200 * 640, 0, 3 * 640);   /* the driver zero-fills a lost span */
    memset(bayer, 0, 640);
    CHECK_EQ_INT(pre_video_frame(&p, &fv), 0);
    CHECK_EQ_INT(p.video.bad_rows_any, 1);
    for (int y = 0; y < 480; y++) {
        int want = y <= 1 || (y >= 199 && y <= 203);
        CHECK_EQ_INT((int)(p.video.bad_rows[y >> 6] >> (y & 63)) & 1, want);
    }
    CHECK(!memcmp(p.video.grey + 199 * 640, grey_ref + 198 * 640, 640));
    CHECK(!memcmp(p.video.grey + 203 * 640, grey_ref + 198 * 640, 640));
    CHECK(!memcmp(p.video.grey_avg + 201 * 640, p.video.grey_avg + 198 * 640, 640));
    CHECK(!memcmp(p.video.grey + 0 * 640, grey_ref + 2 * 640, 640));
    CHECK(!memcmp(p.video.grey + 204 * 640, grey_ref + 204 * 640, 640));
}

TEST(other_modes_are_refused)
{
    struct avb_arena a;
    avb_arena_init(&a, "t", mem, sizeof mem);
    struct pre_ctx p;
    CHECK_EQ_INT(pre_init(&p, NULL, 0, &a), 0);
    struct kin_frame_info info = { 0 };
    struct kin_frame f = frame_of(packed, sizeof packed, KIN_DEPTH_10BIT, &info);
    CHECK_EQ_INT(pre_depth_frame(&p, &f), -ENOTSUP);
    f = frame_of(bayer, sizeof bayer, KIN_VIDEO_IR, &info);
    CHECK_EQ_INT(pre_video_frame(&p, &f), -ENOTSUP);
}

int main(void)
{
    RUN(depth_and_video_match_the_driver_converters);
    RUN(outputs_are_made_only_when_asked_for);
    RUN(damaged_rows_read_no_reading);
    RUN(damaged_video_rows_are_marked_and_filled);
    RUN(other_modes_are_refused);
    return test_summary();
}
