/* SPDX-License-Identifier: Apache-2.0 */
/* pv_fb.h — Linux framebuffer (/dev/fb0) backend for kiosks: show a preview image full-screen.
 *
 * pv_fb_open(path, NULL) asks the device for its geometry (FBIOGET_VSCREENINFO: xres, yres,
 * bits_per_pixel, red/green/blue offset+length; FBIOGET_FSCREENINFO: line_length) and mmaps
 * line_length * yres bytes. pv_fb_open(path, "WxHxBPP") instead treats path as a regular file
 * with a fake geometry (16 = RGB565, 24 = BGR888 as fbcon lays it out, 32 = XRGB8888), grown
 * to size, so tests and headless boxes run the same code. Pixel conversion honours any
 * offset/length masks of 8, 16, 24 or 32 bits per pixel (little-endian framebuffer memory).
 * The image is centred and clipped; the rest of the screen is cleared once at open. */
#ifndef AVB_PV_FB_H
#define AVB_PV_FB_H
#include <stddef.h>
#include <stdint.h>
#include "preview/pv_raster.h"

struct pv_fb_channel { uint8_t offset, length; };

struct pv_fb {
    int fd;
    uint8_t *mem;
    size_t len;
    int xres, yres, bpp, line_length;
    struct pv_fb_channel r, g, b;
};

/* Returns 0 or -errno (logged with the path and the failing step). */
int pv_fb_open(struct pv_fb *fb, const char *path, const char *fake_geometry);
/* Writes im, centred. */
void pv_fb_show(struct pv_fb *fb, const struct pv_image *im);
/* Packs one RGB888 colour in the framebuffer's format (exposed for tests). */
uint32_t pv_fb_pack(const struct pv_fb *fb, uint8_t r, uint8_t g, uint8_t b);
void pv_fb_close(struct pv_fb *fb);
#endif
