/* SPDX-License-Identifier: Apache-2.0 */
#include "preprocess/preprocess.h"
#include <errno.h>
#include <string.h>
#include "core/log.h"
#include "kinect/kin_decode.h"

#define NPIX (PRE_W * PRE_H)
#define ALIGN_SLACK 64 /* per image: the arena's alignment padding, at most */

size_t pre_arena_bytes(int with_reg, unsigned outputs)
{
    size_t n = 2 * (NPIX + ALIGN_SLACK);                           /* grey, grey_avg */
    if (with_reg) n += 2 * NPIX + ALIGN_SLACK;                      /* reg_mm */
    if (outputs & PRE_OUT_RAW) n += 2 * NPIX + ALIGN_SLACK;
    if (with_reg && (outputs & PRE_OUT_MM)) n += 2 * NPIX + ALIGN_SLACK;
    if (outputs & (PRE_OUT_RGB | PRE_OUT_RGB_LAZY)) n += 3 * NPIX + ALIGN_SLACK;
    if (outputs & PRE_OUT_RGB_LAZY) n += NPIX + ALIGN_SLACK;
    return n;
}

int pre_init(struct pre_ctx *p, const struct kin_reg *reg, unsigned outputs, struct avb_arena *a)
{
    memset(p, 0, sizeof *p);
    p->reg = reg;
    p->outputs = outputs;
    int bad = 0;
#define NEW(ptr, type, n, what) do { (ptr) = AVB_ARENA_NEW(a, type, (n), what); bad |= !(ptr); } while (0)
    NEW(p->video.grey, uint8_t, NPIX, "pre grey");
    NEW(p->video.grey_avg, uint8_t, NPIX, "pre grey avg");
    if (outputs & PRE_OUT_RAW) NEW(p->depth.raw, uint16_t, NPIX, "pre depth raw");
    if (outputs & (PRE_OUT_RGB | PRE_OUT_RGB_LAZY)) NEW(p->video.rgb, uint8_t, NPIX * 3, "pre rgb");
    if (outputs & PRE_OUT_RGB_LAZY) NEW(p->bayer, uint8_t, NPIX, "pre bayer");
    if (reg) {
        NEW(p->depth.reg_mm, uint16_t, NPIX, "pre depth registered");
        if (outputs & PRE_OUT_MM) NEW(p->depth.mm, uint16_t, NPIX, "pre depth mm");
    }
#undef NEW
    return bad ? -ENOMEM : 0;
}

int pre_depth_frame(struct pre_ctx *p, const struct kin_frame *f)
{
    if (f->mode->id != KIN_DEPTH_11BIT) return -ENOTSUP;
    if (kin_frame_raw_u16(f)) {
        LOG_E("pre", "depth frame delivered unpacked (kin_settings.depth_u16): the stage takes the wire bytes");
        return -ENOTSUP;
    }
    int r = kin_depth_decode(p->reg, f->data, f->bytes, f->info, p->depth.raw, p->depth.mm, p->depth.reg_mm);
    if (r) return r;
    p->depth.damaged_rows = f->info->damaged ? f->info->damaged_rows : 0;
    p->depth.timestamp = f->info->timestamp;
    return 0;
}

/* The damaged rows of a Bayer frame as image rows, one row wider each side (bilinear demosaic). */
static int video_bad_rows(const struct kin_frame_info *info, uint64_t *bad)
{
    memset(bad, 0, sizeof(uint64_t) * ((PRE_H + 63) / 64));
    if (!info->damaged || !info->damaged_rows) return 0;
    for (int y = 0; y < PRE_H; y++) {
        if (!kin_row_damaged(info, (unsigned)y)) continue;
        for (int k = y - 1; k <= y + 1; k++)
            if (k >= 0 && k < PRE_H) bad[k >> 6] |= 1ull << (k & 63);
    }
    return 1;
}

/* A lost row takes the nearest good row above it (below it for the top rows): the stages see a
 * plausible image, never a black band, and the marks say where it is not real. */
static void fill_bad_rows(uint8_t *img, int w, int h, const uint64_t *bad)
{
    int good = -1;
    for (int y = 0; y < h; y++)
        if (!((bad[y >> 6] >> (y & 63)) & 1)) { good = y; break; }
    if (good < 0) return;                 /* nothing intact to copy from */
    for (int y = 0; y < h; y++) {
        if (!((bad[y >> 6] >> (y & 63)) & 1)) { good = y; continue; }
        memcpy(img + (size_t)y * w, img + (size_t)good * w, (size_t)w);
    }
}

int pre_video_frame(struct pre_ctx *p, const struct kin_frame *f)
{
    if (f->mode->id != KIN_VIDEO_BAYER) return -ENOTSUP;
    if (f->bytes < NPIX) return -EINVAL;
    uint8_t *rgb = (p->outputs & PRE_OUT_RGB) ? p->video.rgb : NULL;
    int r = kin_bayer_decode(f->data, PRE_W, PRE_H, rgb, p->video.grey, p->video.grey_avg);
    if (r) return r;
    if (p->bayer) { memcpy(p->bayer, f->data, NPIX); p->have_bayer = 1; }
    p->rgb_fresh = rgb != NULL;
    p->video.damaged_rows = f->info->damaged ? f->info->damaged_rows : 0;
    p->video.bad_rows_any = video_bad_rows(f->info, p->video.bad_rows);
    if (p->video.bad_rows_any) {
        fill_bad_rows(p->video.grey, PRE_W, PRE_H, p->video.bad_rows);
        fill_bad_rows(p->video.grey_avg, PRE_W, PRE_H, p->video.bad_rows);
    }
    p->video.timestamp = f->info->timestamp;
    return 0;
}

const uint8_t *pre_video_rgb(struct pre_ctx *p)
{
    if (!p->video.rgb) return NULL;
    if (!p->rgb_fresh) {
        if (!p->have_bayer) return NULL;
        if (kin_bayer_decode(p->bayer, PRE_W, PRE_H, p->video.rgb, NULL, NULL)) return NULL;
        p->rgb_fresh = 1;
    }
    return p->video.rgb;
}

void pre_rgb_to_luma(const uint8_t *rgb, uint8_t *grey, size_t n)
{
    for (size_t i = 0; i < n; i++, rgb += 3)
        grey[i] = (uint8_t)((77u * rgb[0] + 150u * rgb[1] + 29u * rgb[2] + 128u) >> 8);
}

void pre_rgb_to_avg(const uint8_t *rgb, uint8_t *grey, size_t n)
{
    for (size_t i = 0; i < n; i++, rgb += 3)
        grey[i] = (uint8_t)((rgb[0] + rgb[1] + rgb[2]) / 3u);
}
