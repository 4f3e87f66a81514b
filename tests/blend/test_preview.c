/* SPDX-License-Identifier: Apache-2.0 */
/* test_preview.c — rasteriser (coverage, z-buffer, shading), face holes, framebuffer, PPM reader. */
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <unistd.h>
#include "blend/blend_eval.h"
#include "blend_fixture.h"
#include "core/log.h"
#include "preview/pv_fb.h"
#include "preview/pv_io.h"
#include "preview/pv_raster.h"

static uint8_t mem[16 << 20];

static const uint8_t *px(const struct pv_image *im, int x, int y) { return im->rgb + (long)y * im->stride + x * 3; }

/* Two squares (two triangles each, counter-clockwise from +z): a far one filling the view, a near
 * small one in the middle. */
TEST(zbuffer_and_coverage)
{
    struct avb_arena a;
    struct pv_ctx c;
    struct pv_image im;
    static const uint16_t tri[] = { 0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7 };
    float v[] = { -10, -10, 0, 10, -10, 0, 10, 10, 0, -10, 10, 0,         /* far, z = 0 */
                  -3, -3, 3.5f, 3, -3, 6.5f, 3, 3, 6.5f, -3, 3, 3.5f };   /* near, tilted, z 3.5..6.5 */
    avb_arena_init(&a, "t", mem, sizeof mem);
    CHECK_EQ_INT(pv_ctx_init(&c, &a, 8, tri, 4), 0);
    CHECK_EQ_INT(c.nholes, 1);   /* the two squares have two outlines: the longest counts as outline */
    CHECK_EQ_INT(pv_image_init(&im, &a, 100, 100), 0);
    struct pv_view vw = { .mm_per_px = 0.25f };   /* 20 mm square = 80 px, centred */
    CHECK_EQ_INT(pv_render(&c, &im, 0, 0, 100, 100, v, &vw), 0);
    /* the near square was drawn (it is a hole fan too here, but the z-buffer decides): centre pixel
     * differs from the far square's pixel and from the background */
    const uint8_t *bg = px(&im, 2, 2), *far = px(&im, 20, 50), *mid = px(&im, 50, 50);
    CHECK(bg[0] == 60 && bg[1] == 64 && bg[2] == 72);
    CHECK(far[0] != 60);
    CHECK(memcmp(far, mid, 3) != 0);
    /* shading: a face towards the light is brighter than one turned away */
    struct pv_view turned = { .mm_per_px = 0.25f, .yaw_deg = 60 };
    pv_image_fill(&im, 0, 0, 0);
    CHECK_EQ_INT(pv_render(&c, &im, 0, 0, 100, 100, v, &turned), 0);
    int lit_turned = px(&im, 50, 30)[0];
    pv_image_fill(&im, 0, 0, 0);
    CHECK_EQ_INT(pv_render(&c, &im, 0, 0, 100, 100, v, &vw), 0);
    int lit_front = px(&im, 50, 30)[0];
    CHECK(lit_front > lit_turned);
    /* back faces are culled on request: the far square flipped is not drawn */
    static const uint16_t flipped[] = { 0, 2, 1, 0, 3, 2 };
    struct pv_ctx c2;
    CHECK_EQ_INT(pv_ctx_init(&c2, &a, 4, flipped, 2), 0);
    pv_image_fill(&im, 1, 2, 3);
    struct pv_view cull = { .mm_per_px = 0.25f, .cull_back = 1 };
    CHECK_EQ_INT(pv_render(&c2, &im, 0, 0, 100, 100, v, &cull), 0);
    CHECK(px(&im, 20, 50)[0] == 1);
    CHECK_EQ_INT(pv_render(&c2, &im, 0, 0, 100, 100, v, &vw), 0);   /* two-sided by default */
    CHECK(px(&im, 20, 50)[0] != 1);
    CHECK_EQ_INT(pv_render(&c, &im, 50, 50, 100, 100, v, &vw), -EINVAL);   /* viewport outside */
}

TEST(face_holes_and_motion)
{
    NEED_FIXTURE();
    struct avb_arena a;
    struct pv_ctx c;
    struct pv_image im;
    struct pv_view vw;
    avb_arena_init(&a, "t", mem, sizeof mem);
    CHECK_EQ_INT(pv_ctx_init(&c, &a, fix_basis.n_vertices, fix_basis.triangles, fix_basis.n_triangles), 0);
    CHECK_EQ_INT(c.nholes, 3);   /* two eyes and the mouth */
    pv_ctx_paint(&c, fix_basis.neutral_mm_q10, fix_basis.landmarks, fix_basis.n_landmarks);
    CHECK_EQ_INT(pv_image_init(&im, &a, 200, 240), 0);
    pv_view_fit(&vw, &c, fix_basis.neutral_mm_q10, 200, 240, 0);
    static int32_t v[BG_NV * 3], scr[BG_NV * 3];
    int16_t w[BLEND_MAX_TARGETS] = { 0 };
    blend_eval_one(&fix_basis, w, v, scr);
    CHECK_EQ_INT(pv_render_q10(&c, &im, 0, 0, 200, 240, v, &vw), 0);
    /* count dark mouth-interior pixels before and after a jaw drop */
    int dark0 = 0, dark1 = 0, face = 0;
    for (int i = 0; i < 200 * 240; i++) {
        const uint8_t *p = im.rgb + i * 3;
        dark0 += p[0] < 90 && p[1] < 40;
        face += p[0] > 150 && p[1] > 110;
    }
    w[blend_basis_find(&fix_basis, "AU26")] = 32767;
    blend_eval_one(&fix_basis, w, v, scr);
    pv_image_fill(&im, 60, 64, 72);
    CHECK_EQ_INT(pv_render_q10(&c, &im, 0, 0, 200, 240, v, &vw), 0);
    for (int i = 0; i < 200 * 240; i++) dark1 += im.rgb[i * 3] < 90 && im.rgb[i * 3 + 1] < 40;
    /* sclera pixels (near white) before and after a blink */
    int white0 = 0, white1 = 0;
    memset(w, 0, sizeof w);
    blend_eval_one(&fix_basis, w, v, scr);
    pv_image_fill(&im, 60, 64, 72);
    pv_render_q10(&c, &im, 0, 0, 200, 240, v, &vw);
    for (int i = 0; i < 200 * 240; i++) white0 += im.rgb[i * 3] > 180 && im.rgb[i * 3 + 2] > 170 && im.rgb[i * 3 + 1] > 175;
    w[blend_basis_find(&fix_basis, "AU45")] = 32767;
    blend_eval_one(&fix_basis, w, v, scr);
    pv_image_fill(&im, 60, 64, 72);
    pv_render_q10(&c, &im, 0, 0, 200, 240, v, &vw);
    for (int i = 0; i < 200 * 240; i++) white1 += im.rgb[i * 3] > 180 && im.rgb[i * 3 + 2] > 170 && im.rgb[i * 3 + 1] > 175;
    NOTE("face pixels %d, mouth interior %d -> %d with AU26, sclera %d -> %d with AU45", face, dark0, dark1, white0, white1);
    CHECK(white0 > 30 && white1 * 10 < white0);
    CHECK(face > 200 * 240 / 3);
    CHECK(dark0 > 50 && 2 * dark1 > 3 * dark0);   /* measured 212 -> 384 at 200x240 */
}

TEST(framebuffer_formats)
{
    struct avb_arena a;
    struct pv_image im;
    struct pv_fb fb;
    char path[] = "/tmp/avb_fb_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd < 0) return;
    close(fd);
    avb_arena_init(&a, "t", mem, sizeof mem);
    CHECK_EQ_INT(pv_image_init(&im, &a, 4, 2), 0);
    pv_image_fill(&im, 255, 128, 0);
    memcpy(im.rgb, "\x10\x20\x30", 3);
    CHECK_EQ_INT(pv_fb_open(&fb, path, "8x4x16"), 0);
    CHECK_EQ_INT(fb.line_length, 16);
    CHECK_EQ_INT(pv_fb_pack(&fb, 255, 128, 0), 0xFC00u);   /* RGB565: 11111 100000 00000 */
    pv_fb_show(&fb, &im);                                  /* centred: origin (2, 1) */
    const uint8_t *m = fb.mem;
    CHECK_EQ_INT(m[1 * 16 + 2 * 2] | m[1 * 16 + 2 * 2 + 1] << 8, (0x10 >> 3) << 11 | (0x20 >> 2) << 5 | (0x30 >> 3));
    CHECK_EQ_INT(m[2 * 16 + 5 * 2] | m[2 * 16 + 5 * 2 + 1] << 8, 0xFC00);
    CHECK_EQ_INT(m[0], 0);                                 /* outside the image: cleared */
    pv_fb_close(&fb);
    CHECK_EQ_INT(pv_fb_open(&fb, path, "8x4x32"), 0);
    CHECK_EQ_INT(pv_fb_pack(&fb, 0x10, 0x20, 0x30), 0x102030u);   /* XRGB8888 */
    pv_fb_show(&fb, &im);
    m = fb.mem;
    CHECK(m[1 * 32 + 2 * 4] == 0x30 && m[1 * 32 + 2 * 4 + 1] == 0x20 && m[1 * 32 + 2 * 4 + 2] == 0x10);   /* B G R X */
    pv_fb_close(&fb);
    /* the real path on a regular file: no framebuffer ioctls */
    CHECK(pv_fb_open(&fb, path, NULL) < 0);
    CHECK_EQ_INT(pv_fb_open(&fb, path, "8x4x12"), -EINVAL);
    unlink(path);
}

TEST(ppm_reader)
{
    struct avb_arena a;
    struct pv_image im;
    char path[] = "/tmp/avb_ppm_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd < 0) return;
    const char good[] = "P6\n# comment\n2 1\n255\n\x01\x02\x03\x04\x05\x06";
    CHECK_EQ_INT(write(fd, good, sizeof good - 1), (long long)sizeof good - 1);
    close(fd);
    avb_arena_init(&a, "t", mem, sizeof mem);
    CHECK_EQ_INT(pv_ppm_read(path, &a, &im), 0);
    CHECK(im.w == 2 && im.h == 1 && im.rgb[3] == 4 && im.rgb[5] == 6);
    fd = open(path, O_WRONLY | O_TRUNC);
    CHECK_EQ_INT(write(fd, "P6\n2 1\n65535\n", 13), 13);
    close(fd);
    avb_log_set_sink(fix_sink, NULL);
    CHECK_EQ_INT(pv_ppm_read(path, &a, &im), -EINVAL);
    avb_log_set_sink(NULL, NULL);
    CHECK(strstr(fix_log, "maxval 65535") != NULL);
    unlink(path);
}

int main(void)
{
    RUN(zbuffer_and_coverage);
    RUN(face_holes_and_motion);
    RUN(framebuffer_formats);
    RUN(ppm_reader);
    return test_summary();
}
