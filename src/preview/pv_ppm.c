/* SPDX-License-Identifier: Apache-2.0 */
/* pv_ppm.c — binary PPM (P6, maxval 255) reader for the camera image beside the avatar. */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include "core/log.h"
#include "preview/pv_io.h"

/* Next header integer, skipping white space and # comments. */
static int ppm_int(FILE *f, int *v)
{
    int c;
    for (;;) {
        c = fgetc(f);
        if (c == '#') {
            while (c != '\n' && c != EOF) c = fgetc(f);
        } else if (c != ' ' && c != '\t' && c != '\n' && c != '\r') {
            break;
        }
    }
    if (c < '0' || c > '9') return -EINVAL;
    *v = 0;
    while (c >= '0' && c <= '9') {
        if (*v > 100000) return -EINVAL;
        *v = *v * 10 + (c - '0');
        c = fgetc(f);
    }
    return 0;   /* the one white-space byte after maxval is consumed here */
}

int pv_ppm_read(const char *path, struct avb_arena *a, struct pv_image *im)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        int e = errno;
        LOG_E("preview", "%s: %s", path, strerror(e));
        return -e;
    }
    char magic[2];
    int w = 0, h = 0, maxval = 0, rc = -EINVAL;
    if (fread(magic, 1, 2, f) != 2 || magic[0] != 'P' || magic[1] != '6') {
        LOG_E("preview", "%s: not a binary PPM (magic is not P6)", path);
    } else if (ppm_int(f, &w) || ppm_int(f, &h) || ppm_int(f, &maxval)) {
        LOG_E("preview", "%s: bad width/height/maxval in the PPM header", path);
    } else if (maxval != 255) {
        LOG_E("preview", "%s: maxval %d, only 255 (8 bits per sample) is supported", path, maxval);
    } else if ((rc = pv_image_init(im, a, w, h)) != 0) {
        LOG_E("preview", "%s: %dx%d image does not fit (%d)", path, w, h, rc);
    } else if (fread(im->rgb, 3, (size_t)w * h, f) != (size_t)w * h) {
        LOG_E("preview", "%s: pixel data shorter than %dx%dx3 bytes", path, w, h);
        rc = -EINVAL;
    }
    fclose(f);
    return rc;
}
