/* SPDX-License-Identifier: Apache-2.0 */
/* src/input on hostile files: image headers claiming more pixels than the limits are refused
 * before decoding with the file and the limit named, an OpenCV exception (a TIFF over OpenCV's own
 * pixel limit, a format we do not read headers of) comes back as an error, a folder skips the bad
 * image and goes on, and a video with a damaged frame (real clip, one bit flipped) keeps going. */
#include "../support/test.h"
#include "../support/log_capture.h"
#include "core/log.h"
#include "input/input.h"
#include <errno.h>
#include <stdint.h>
#include <sys/stat.h>
#include <unistd.h>


static char dir[64];
static const char *path_in(const char *name)
{
    static char p[4][128];
    static int k;
    k = (k + 1) % 4;
    snprintf(p[k], sizeof p[k], "%s/%s", dir, name);
    return p[k];
}

static int write_file(const char *path, const void *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    size_t w = fwrite(data, 1, n, f);
    fclose(f);
    return w == n ? 0 : -1;
}

static void put_be32(uint8_t *p, uint32_t v) { p[0] = (uint8_t)(v >> 24); p[1] = (uint8_t)(v >> 16); p[2] = (uint8_t)(v >> 8); p[3] = (uint8_t)v; }

/* A PNG signature and IHDR chunk claiming w x h (the rest does not matter: refused before decoding). */
static int write_png_header(const char *path, uint32_t w, uint32_t h)
{
    uint8_t b[33] = { 0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R' };
    put_be32(b + 16, w);
    put_be32(b + 20, h);
    b[24] = 8; b[25] = 2;
    return write_file(path, b, sizeof b);
}

/* A small valid colour image (binary PPM). */
static int write_ppm(const char *path, int w, int h)
{
    char hdr[32];
    int n = snprintf(hdr, sizeof hdr, "P6 %d %d 255\n", w, h);
    size_t sz = (size_t)n + (size_t)w * h * 3;
    uint8_t *b = malloc(sz);
    memcpy(b, hdr, (size_t)n);
    for (size_t i = (size_t)n; i < sz; i++) b[i] = (uint8_t)(i * 7);
    int r = write_file(path, b, sz);
    free(b);
    return r;
}

/* A little-endian TIFF whose IFD says 60000 x 60000, 8-bit grey: OpenCV's TIFF decoder reads the
 * header and imread throws (its own CV_IO_MAX_IMAGE_PIXELS). */
static int write_tiff_header(const char *path)
{
    static const uint16_t ent[][2] = { { 256, 4 }, { 257, 4 }, { 258, 3 }, { 259, 3 }, { 262, 3 }, { 273, 4 },
                                       { 277, 3 }, { 278, 4 }, { 279, 4 } };
    static const uint32_t val[] = { 60000, 60000, 8, 1, 1, 200, 1, 60000, 100 };
    uint8_t b[300] = { 'I', 'I', 42, 0, 8, 0, 0, 0, 9, 0 };
    for (int i = 0; i < 9; i++) {
        uint8_t *e = b + 10 + 12 * i;
        e[0] = (uint8_t)ent[i][0]; e[1] = (uint8_t)(ent[i][0] >> 8);
        e[2] = (uint8_t)ent[i][1];
        e[4] = 1;
        e[8] = (uint8_t)val[i]; e[9] = (uint8_t)(val[i] >> 8); e[10] = (uint8_t)(val[i] >> 16);
    }
    return write_file(path, b, sizeof b);
}

TEST(oversized_headers_are_refused_before_decoding)
{
    uint8_t *rgb = NULL;
    int w = 0, h = 0;
    CHECK_EQ_INT(write_png_header(path_in("big.png"), 60000, 60000), 0);
    capture_start();
    CHECK_EQ_INT(inp_load_image(path_in("big.png"), &rgb, &w, &h), -EFBIG);
    capture_stop();
    CHECK(strstr(logbuf, "big.png: the PNG header says 60000x60000 pixels") != NULL);
    CHECK(strstr(logbuf, "limit of 8192 px per side") != NULL);

    static const char pgm[] = "P5 100000 100000 255\n";
    CHECK_EQ_INT(write_file(path_in("big.pgm"), pgm, sizeof pgm - 1), 0);
    capture_start();
    CHECK_EQ_INT(inp_load_image(path_in("big.pgm"), &rgb, &w, &h), -EFBIG);
    capture_stop();
    CHECK(strstr(logbuf, "big.pgm: the PNM header says 100000x100000 pixels") != NULL);

    /* a JPEG whose frame header (SOF0) says 9000 x 100 */
    static const uint8_t jpg[] = { 0xFF, 0xD8, 0xFF, 0xE0, 0, 4, 0, 0, 0xFF, 0xC0, 0, 11, 8, 0, 100, 0x23, 0x28, 1, 1, 0x11, 0 };
    CHECK_EQ_INT(write_file(path_in("wide.jpg"), jpg, sizeof jpg), 0);
    capture_start();
    CHECK_EQ_INT(inp_load_image(path_in("wide.jpg"), &rgb, &w, &h), -EFBIG);
    capture_stop();
    CHECK(strstr(logbuf, "wide.jpg: the JPEG frame header says 9000x100 pixels") != NULL);
    if (!strstr(logbuf, "9000x100")) NOTE("log: %s", logbuf);
    CHECK(rgb == NULL);
}

TEST(opencv_exceptions_become_errors)
{
    uint8_t *rgb = NULL;
    int w = 0, h = 0;
    CHECK_EQ_INT(write_tiff_header(path_in("big.tif")), 0);
    capture_start();
    int r = inp_load_image(path_in("big.tif"), &rgb, &w, &h); /* before: cv::Exception, abort */
    capture_stop();
    CHECK(r < 0);
    CHECK(strstr(logbuf, "big.tif: cannot decode the image") != NULL);
    CHECK_EQ_INT(write_ppm(path_in("ok.ppm"), 40, 30), 0);
    CHECK_EQ_INT(inp_load_image(path_in("ok.ppm"), &rgb, &w, &h), 0);
    CHECK(w == 40 && h == 30 && rgb && rgb[0] == (uint8_t)(13 * 7) && rgb[2] == (uint8_t)(15 * 7)); /* PPM is RGB: the bytes as written */
    free(rgb);
}

TEST(a_folder_skips_the_bad_image_and_goes_on)
{
    char sub[128];
    snprintf(sub, sizeof sub, "%s/folder", dir);
    mkdir(sub, 0700);
    char p[3][160];
    snprintf(p[0], sizeof p[0], "%s/a.ppm", sub);
    snprintf(p[1], sizeof p[1], "%s/b.png", sub);
    snprintf(p[2], sizeof p[2], "%s/c.tif", sub);
    char p3[160];
    snprintf(p3, sizeof p3, "%s/d.ppm", sub);
    CHECK_EQ_INT(write_ppm(p[0], 64, 48), 0);
    CHECK_EQ_INT(write_png_header(p[1], 60000, 60000), 0);
    CHECK_EQ_INT(write_tiff_header(p[2]), 0);
    CHECK_EQ_INT(write_ppm(p3, 32, 24), 0);
    struct inp_source *s = NULL;
    CHECK_EQ_INT(inp_open(sub, 64, 48, &s), 0);
    if (!s) return;
    static uint8_t rgb[64 * 48 * 3];
    const char *name = NULL;
    int got[3];
    capture_start();
    got[0] = inp_next(s, rgb, &name, NULL);
    CHECK(name && strstr(name, "a.ppm"));
    got[1] = inp_next(s, rgb, &name, NULL);
    CHECK(name && strstr(name, "d.ppm"));
    got[2] = inp_next(s, rgb, &name, NULL);
    capture_stop();
    inp_close(s);
    CHECK(got[0] == 1 && got[1] == 1 && got[2] == 0);
    CHECK(strstr(logbuf, "b.png: skipped") != NULL);
    CHECK(strstr(logbuf, "c.tif: skipped") != NULL);
    CHECK(strstr(logbuf, "2 of 4 images skipped") != NULL);
    unlink(p[0]); unlink(p[1]); unlink(p[2]); unlink(p3);
    rmdir(sub);
}

/* A real MPEG-4 clip with one bit flipped in the start code of frame 102 (a VOP start code 0xB6
 * becomes 0xB4): OpenCV's read fails on that frame, and used to end the video there. */
TEST(a_damaged_video_frame_is_skipped)
{
    const char *data = test_shared_data();
    if (!data) SKIP("shared test data absent (../shared/data)");
    char src[4200];
    snprintf(src, sizeof src, "%s/faces/interview-clips/0294_02_004_angelina_jolie.avi", data);
    FILE *f = fopen(src, "rb");
    if (!f) SKIP("interview clip absent");
    static uint8_t buf[4 << 20];
    size_t n = fread(buf, 1, sizeof buf, f);
    fclose(f);
    const size_t at = 329309; /* 00 00 01 b6 of that frame */
    CHECK(n > at && buf[at] == 0xB6 && buf[at - 1] == 1);
    buf[at] ^= 2;
    CHECK_EQ_INT(write_file(path_in("flip.avi"), buf, n), 0);
    struct inp_source *s = NULL;
    CHECK_EQ_INT(inp_open(path_in("flip.avi"), 160, 120, &s), 0);
    if (!s) return;
    static uint8_t rgb[160 * 120 * 3];
    int frames = 0, r;
    capture_start();
    while ((r = inp_next(s, rgb, NULL, NULL)) == 1) frames++;
    capture_stop();
    inp_close(s);
    NOTE("%d frames of 279 decoded; log: %s", frames, logbuf);
    CHECK_EQ_INT(r, 0);
    CHECK_EQ_INT(frames, 278);
    CHECK(strstr(logbuf, "1 damaged frame(s) could not be decoded after frame 101") != NULL);
    unlink(path_in("flip.avi"));
}

/* A missing camera or file is named as missing, before OpenCV is asked (its answer, a failed open,
 * used to read "format not supported by OpenCV's backends?"). */
TEST(a_missing_device_or_file_is_reported_missing)
{
    struct inp_source *s = NULL;
    capture_start();
    int r = inp_open("/dev/video97", 64, 48, &s);
    capture_stop();
    NOTE("log: %s", logbuf);
    CHECK_EQ_INT(r, -ENODEV);
    CHECK(s == NULL);
    CHECK(strstr(logbuf, "/dev/video97: no such device") != NULL);
    CHECK(strstr(logbuf, "format not supported") == NULL);
    capture_start();
    r = inp_open(path_in("no-such-clip.avi"), 64, 48, &s);
    capture_stop();
    CHECK_EQ_INT(r, -ENOENT);
    CHECK(strstr(logbuf, "no-such-clip.avi: no such file or folder") != NULL);
    CHECK(strstr(logbuf, "format not supported") == NULL);
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/avb_input_test_%d", (int)getpid());
    mkdir(dir, 0700);
    RUN(oversized_headers_are_refused_before_decoding);
    RUN(opencv_exceptions_become_errors);
    RUN(a_folder_skips_the_bad_image_and_goes_on);
    RUN(a_damaged_video_frame_is_skipped);
    RUN(a_missing_device_or_file_is_reported_missing);
    unlink(path_in("big.png")); unlink(path_in("big.pgm")); unlink(path_in("wide.jpg"));
    unlink(path_in("big.tif")); unlink(path_in("ok.ppm"));
    rmdir(dir);
    return test_summary();
}
