/* SPDX-License-Identifier: Apache-2.0 */
/* kin_dump.c — our driver's side of the libfreenect differential test (test_kin_lfdiff.sh): opens
 * the Kinect through drivers/kinect over libusb (run it with build/libusb-replay.so preloaded),
 * takes the first N complete depth frames and writes each as OUTDIR/d-I.pgm, "P5 640 480 65535\n"
 * + 640x480 uint16 host-endian, the way fn_peer/fakenect do: raw 11-bit, mm (kin_depth_to_mm) or
 * registered (kin_depth_register).
 * With -v rgb it takes video frames instead and writes OUTDIR/r-I.ppm ("P6 640 480 255\n" + RGB24
 * from kin_bayer_to_rgb), like fn_peer -v rgb.
 *   kin_dump [-n N] [-d 11bit|mm|registered | -v rgb] OUTDIR      exit 0 ok, 1 error, 2 usage */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/log.h"
#include "kinect/kin_reg.h"
#include "kinect/kin_unpack.h"
#include "kinect/kinect.h"

int main(int argc, char **argv)
{
    int n = 4, opt;
    const char *fmt = "11bit";
    int video = 0;
    while ((opt = getopt(argc, argv, "n:d:v:")) != -1) {
        if (opt == 'n') n = atoi(optarg);
        else if (opt == 'd') fmt = optarg;
        else if (opt == 'v' && !strcmp(optarg, "rgb")) video = 1;
        else return 2;
    }
    if (optind != argc - 1 || n < 1 || (strcmp(fmt, "11bit") && strcmp(fmt, "mm") && strcmp(fmt, "registered"))) {
        fprintf(stderr, "usage: kin_dump [-n N] [-d 11bit|mm|registered | -v rgb] OUTDIR\n");
        return 2;
    }
    const char *out = argv[optind];
    mkdir(out, 0755);
    struct usb_ctx *usb;
    if (usb_init(&usb)) return 1;
    size_t sz = 32u << 20;
    void *mem = malloc(sz);
    struct avb_arena arena;
    avb_arena_init(&arena, "kin_dump", mem, sz);
    struct kin_settings s;
    kin_settings_default(&s);
    s.open_motor = 0;
    struct kin_dev *dev;
    if (kin_open(usb, NULL, 0, &s, video ? KIN_MODE_NONE : KIN_DEPTH_11BIT, video ? KIN_VIDEO_BAYER : KIN_MODE_NONE,
                 &arena, &dev)) return 1;
    const struct kin_reg *reg = kin_registration(dev);
    if ((!reg && !video) || kin_start_streams(dev)) return 1;
    static uint16_t raw[640 * 480], px[640 * 480];
    static uint8_t rgb[640 * 480 * 3];
    int got = 0, rc = 0, st = video ? KIN_STREAM_VIDEO : KIN_STREAM_DEPTH;
    for (int it = 0; it < 20000 && got < n; it++) {
        if (kin_poll(dev, 5) < 0) { rc = 1; break; }
        struct kin_frame f;
        while (got < n && kin_frame_get(dev, st, &f) == 0) {
            if (!f.info->damaged && video) {
                kin_bayer_to_rgb(f.data, rgb, 640, 480);
                char path[4200];
                snprintf(path, sizeof path, "%.4000s/r-%d.ppm", out, got);
                FILE *o = fopen(path, "wb");
                if (!o || fputs("P6 640 480 255\n", o) < 0 || fwrite(rgb, 1, sizeof rgb, o) != sizeof rgb) rc = 1;
                if (o) fclose(o);
                got++;
            } else if (!f.info->damaged) {
                kin_unpack11(f.data, f.bytes, raw, 640 * 480);
                if (!strcmp(fmt, "mm")) kin_depth_to_mm(reg, raw, px, 640 * 480);
                else if (!strcmp(fmt, "registered")) kin_depth_register(reg, raw, px);
                else memcpy(px, raw, sizeof px);
                char path[4200];
                snprintf(path, sizeof path, "%.4000s/d-%d.pgm", out, got);
                FILE *o = fopen(path, "wb");
                if (!o || fputs("P5 640 480 65535\n", o) < 0 || fwrite(px, 1, sizeof px, o) != sizeof px) rc = 1;
                if (o) fclose(o);
                got++;
            }
            kin_frame_release(dev, st, &f);
        }
    }
    kin_stop_streams(dev);
    kin_close(dev);
    usb_exit(usb);
    free(mem);
    if (got < n) { fprintf(stderr, "kin_dump: %d of %d frames\n", got, n); return 1; }
    return rc;
}
