/* SPDX-License-Identifier: Apache-2.0 */
/* pv_fb.c — framebuffer output (see pv_fb.h). */
#include "preview/pv_fb.h"
#include <errno.h>
#include <fcntl.h>
#include <linux/fb.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include "core/log.h"

static int fake_geometry(struct pv_fb *fb, const char *g)
{
    int w, h, bpp;
    char extra;
    if (sscanf(g, "%dx%dx%d%c", &w, &h, &bpp, &extra) != 3 || w <= 0 || h <= 0 || w > 8192 || h > 8192 ||
        (bpp != 16 && bpp != 24 && bpp != 32)) {
        LOG_E("preview", "fb geometry '%s': expected WxHxBPP with BPP 16, 24 or 32", g);
        return -EINVAL;
    }
    fb->xres = w;
    fb->yres = h;
    fb->bpp = bpp;
    fb->line_length = w * bpp / 8;
    if (bpp == 16) {   /* RGB565 */
        fb->r = (struct pv_fb_channel){ 11, 5 };
        fb->g = (struct pv_fb_channel){ 5, 6 };
        fb->b = (struct pv_fb_channel){ 0, 5 };
    } else {           /* B, G, R bytes in memory (+ X for 32) */
        fb->r = (struct pv_fb_channel){ 16, 8 };
        fb->g = (struct pv_fb_channel){ 8, 8 };
        fb->b = (struct pv_fb_channel){ 0, 8 };
    }
    return 0;
}

int pv_fb_open(struct pv_fb *fb, const char *path, const char *fake)
{
    memset(fb, 0, sizeof *fb);
    fb->fd = open(path, (fake ? O_RDWR | O_CREAT : O_RDWR) | O_CLOEXEC, 0644);
    if (fb->fd < 0) {
        int e = errno;
        LOG_E("preview", "%s: open: %s", path, strerror(e));
        return -e;
    }
    int rc = 0;
    if (fake) {
        rc = fake_geometry(fb, fake);
        if (!rc && ftruncate(fb->fd, (off_t)fb->line_length * fb->yres) < 0) {
            rc = -errno;
            LOG_E("preview", "%s: ftruncate: %s", path, strerror(-rc));
        }
    } else {
        struct fb_var_screeninfo var;
        struct fb_fix_screeninfo fix;
        if (ioctl(fb->fd, FBIOGET_VSCREENINFO, &var) < 0 || ioctl(fb->fd, FBIOGET_FSCREENINFO, &fix) < 0) {
            rc = -errno;
            LOG_E("preview", "%s: FBIOGET_VSCREENINFO/FSCREENINFO: %s (not a framebuffer? use --fb-geometry for a file)",
                  path, strerror(-rc));
        } else {
            fb->xres = (int)var.xres;
            fb->yres = (int)var.yres;
            fb->bpp = (int)var.bits_per_pixel;
            fb->line_length = (int)fix.line_length;
            fb->r = (struct pv_fb_channel){ (uint8_t)var.red.offset, (uint8_t)var.red.length };
            fb->g = (struct pv_fb_channel){ (uint8_t)var.green.offset, (uint8_t)var.green.length };
            fb->b = (struct pv_fb_channel){ (uint8_t)var.blue.offset, (uint8_t)var.blue.length };
            if (fb->bpp % 8 || fb->bpp < 8 || fb->bpp > 32 || fb->line_length < fb->xres * fb->bpp / 8) {
                LOG_E("preview", "%s: unsupported framebuffer: %d bpp, line_length %d for xres %d", path, fb->bpp,
                      fb->line_length, fb->xres);
                rc = -ENOTSUP;
            }
        }
    }
    if (!rc) {
        fb->len = (size_t)fb->line_length * (size_t)fb->yres;
        fb->mem = mmap(NULL, fb->len, PROT_READ | PROT_WRITE, MAP_SHARED, fb->fd, 0);
        if (fb->mem == MAP_FAILED) {
            rc = -errno;
            fb->mem = NULL;
            LOG_E("preview", "%s: mmap %zu bytes: %s", path, fb->len, strerror(-rc));
        }
    }
    if (rc) {
        close(fb->fd);
        fb->fd = -1;
        return rc;
    }
    memset(fb->mem, 0, fb->len);
    return 0;
}

static uint32_t chan(uint8_t v, struct pv_fb_channel c)
{
    if (!c.length) return 0;
    uint32_t x = c.length >= 8 ? (uint32_t)v << (c.length - 8) : (uint32_t)v >> (8 - c.length);
    return x << c.offset;
}

uint32_t pv_fb_pack(const struct pv_fb *fb, uint8_t r, uint8_t g, uint8_t b)
{
    return chan(r, fb->r) | chan(g, fb->g) | chan(b, fb->b);
}

void pv_fb_show(struct pv_fb *fb, const struct pv_image *im)
{
    const int bytes = fb->bpp / 8;
    int ox = (fb->xres - im->w) / 2, oy = (fb->yres - im->h) / 2;
    for (int y = 0; y < im->h; y++) {
        int fy = oy + y;
        if (fy < 0 || fy >= fb->yres) continue;
        const uint8_t *s = im->rgb + (long)y * im->stride;
        uint8_t *d = fb->mem + (long)fy * fb->line_length;
        for (int x = 0; x < im->w; x++) {
            int fx = ox + x;
            if (fx < 0 || fx >= fb->xres) continue;
            uint32_t px = pv_fb_pack(fb, s[x * 3], s[x * 3 + 1], s[x * 3 + 2]);
            for (int k = 0; k < bytes; k++) d[fx * bytes + k] = (uint8_t)(px >> (8 * k));   /* little endian */
        }
    }
}

void pv_fb_close(struct pv_fb *fb)
{
    if (fb->mem) munmap(fb->mem, fb->len);
    if (fb->fd >= 0) close(fb->fd);
    fb->mem = NULL;
    fb->fd = -1;
}
