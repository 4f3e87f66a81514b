/* SPDX-License-Identifier: Apache-2.0 */
// test_pv_png.cpp — our PNG writer (src/preview/pv_png.c) read back by OpenCV's decoder (libpng):
// every pixel equal on flat, gradient, noise and photographic-like content, with a row stride
// larger than the row, sizes 1x1 to 640x480; the files are compressed; bad images are refused.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <cerrno>
#include <cstdint>
#include <vector>
#include <unistd.h>
#include "../support/test.h"
extern "C" {
#include "core/log.h"
#include "preview/pv_io.h"
}

static char dir[] = "/tmp/avb_pv_png.XXXXXX";

// Writes im, decodes it with OpenCV, returns the number of differing bytes (-1: not readable).
static long roundtrip(const struct pv_image *im, const char *name, long *bytes)
{
    std::string path = std::string(dir) + "/" + name;
    if (pv_png_write(path.c_str(), im)) return -1;
    cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
    FILE *f = fopen(path.c_str(), "rb");
    if (f) { fseek(f, 0, SEEK_END); *bytes = ftell(f); fclose(f); }
    if (m.empty() || m.cols != im->w || m.rows != im->h || m.type() != CV_8UC3) return -1;
    long diff = 0;
    for (int y = 0; y < im->h; y++)
        for (int x = 0; x < im->w; x++) {
            const cv::Vec3b &p = m.at<cv::Vec3b>(y, x);      // BGR
            const uint8_t *q = im->rgb + (size_t)y * im->stride + (size_t)x * 3;
            diff += (p[2] != q[0]) + (p[1] != q[1]) + (p[0] != q[2]);
        }
    return diff;
}

struct img {
    std::vector<uint8_t> buf;
    struct pv_image im;
    img(int w, int h, int pad) : buf((size_t)(w * 3 + pad) * h) { im = { w, h, w * 3 + pad, buf.data() }; }
    uint8_t *px(int x, int y) { return buf.data() + (size_t)y * im.stride + (size_t)x * 3; }
};

static uint32_t rng = 12345;
static uint8_t rnd() { rng = rng * 1664525u + 1013904223u; return (uint8_t)(rng >> 24); }

TEST(png_flat_gradient_noise_exact)
{
    const int sizes[][2] = { { 1, 1 }, { 3, 2 }, { 17, 5 }, { 640, 480 } };
    for (auto &s : sizes) {
        img a(s[0], s[1], 7);
        for (int y = 0; y < s[1]; y++)
            for (int x = 0; x < s[0]; x++) {
                uint8_t *p = a.px(x, y);
                if (y < s[1] / 3) { p[0] = 40; p[1] = 90; p[2] = 200; }                // flat
                else if (y < 2 * s[1] / 3) { p[0] = (uint8_t)x; p[1] = (uint8_t)y; p[2] = (uint8_t)(x + y); }
                else { p[0] = rnd(); p[1] = rnd(); p[2] = rnd(); }                   // noise
            }
        long bytes = 0, d = roundtrip(&a.im, "mix.png", &bytes);
        CHECK_EQ_INT(d, 0);
        if (s[0] == 640) {
            NOTE("640x480 mixed: %ld bytes (raw %d)", bytes, 640 * 480 * 3);
            CHECK(bytes < 640 * 480 * 3 * 2 / 3 + 1024);   // a third is noise: the rest must compress
        }
    }
}

TEST(png_smooth_image_compresses)
{
    img a(640, 480, 0);
    for (int y = 0; y < 480; y++)
        for (int x = 0; x < 640; x++) {
            uint8_t *p = a.px(x, y);
            int dx = x - 320, dy = y - 240, r2 = dx * dx + dy * dy;
            p[0] = (uint8_t)(r2 < 150 * 150 ? 230 - r2 / 200 : 30);
            p[1] = (uint8_t)(r2 < 150 * 150 ? 180 - r2 / 300 : 60 + y / 8);
            p[2] = (uint8_t)(120 + (x + y) / 16);
        }
    long bytes = 0, d = roundtrip(&a.im, "smooth.png", &bytes);
    CHECK_EQ_INT(d, 0);
    NOTE("640x480 smooth: %ld bytes", bytes);
    CHECK(bytes > 0 && bytes < 640 * 480 * 3 / 10);
}

TEST(png_bad_input_refused)
{
    img a(4, 4, 0);
    struct pv_image bad = a.im;
    bad.stride = 5;   // shorter than a row
    CHECK_EQ_INT(pv_png_write((std::string(dir) + "/bad.png").c_str(), &bad), -EINVAL);
    bad = a.im;
    bad.w = 0;
    CHECK_EQ_INT(pv_png_write((std::string(dir) + "/bad.png").c_str(), &bad), -EINVAL);
    CHECK(pv_png_write("/nonexistent-dir/x.png", &a.im) < 0);
}

int main(void)
{
    if (!mkdtemp(dir)) return 1;
    RUN(png_flat_gradient_noise_exact);
    RUN(png_smooth_image_compresses);
    RUN(png_bad_input_refused);
    std::string cmd = std::string("rm -rf ") + dir;
    if (system(cmd.c_str())) {}
    return test_summary();
}
