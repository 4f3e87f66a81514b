/* SPDX-License-Identifier: Apache-2.0 */
/* mkseeds_input DIR — the seeds of the input fuzz target: tiny images in every format the input
 * header checks itself (PNG, JPEG, PNM, BMP) and a 4-frame Motion-JPEG AVI (OpenCV's own AVI
 * writer), each prefixed with the target's mode byte (bit 0 image, bit 1 the 640x480 loop fit). */
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

static int put(const std::string &path, unsigned char mode, const std::vector<unsigned char> &bytes)
{
    std::ofstream f(path, std::ios::binary);
    f.put((char)mode);
    f.write((const char *)bytes.data(), (std::streamsize)bytes.size());
    if (!f) { fprintf(stderr, "mkseeds_input: %s: cannot write\n", path.c_str()); return 1; }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 2) { fprintf(stderr, "usage: mkseeds_input DIR\n"); return 2; }
    const std::string dir = argv[1];
    cv::Mat img(12, 16, CV_8UC3);
    for (int y = 0; y < img.rows; y++)
        for (int x = 0; x < img.cols; x++) img.at<cv::Vec3b>(y, x) = cv::Vec3b(x * 16, y * 20, (x ^ y) * 8);
    int rc = 0;
    const char *exts[] = { ".png", ".jpg", ".ppm", ".bmp" };
    for (const char *e : exts) {
        std::vector<unsigned char> b;
        cv::imencode(e, img, b);
        rc |= put(dir + "/img." + (e + 1), 1, b);
        rc |= put(dir + "/fit." + (e + 1), 3, b);
    }
    const std::string tmp = dir + "/.tmp.avi";
    {
        cv::VideoWriter w(tmp, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, cv::Size(16, 12));
        if (!w.isOpened()) { fprintf(stderr, "mkseeds_input: cannot write %s\n", tmp.c_str()); return 1; }
        for (int i = 0; i < 4; i++) w.write(img);
    }
    std::ifstream in(tmp, std::ios::binary);
    std::vector<unsigned char> avi((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::remove(tmp.c_str());
    rc |= put(dir + "/video.avi", 0, avi);
    return rc;
}
