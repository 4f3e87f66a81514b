/* SPDX-License-Identifier: Apache-2.0 */
// lm_oracle — the dlib side of the landmark tests and benchmark (C++17, links dlib and OpenCV; a
// test tool, never part of the product).
//   lm_oracle decode OUT.pgm IN.(jpg|png)   decode once with OpenCV, grey = (r+g+b)/3 as dlib does for
//                                           RGB input; write a binary PGM: both sides read these bytes
//   lm_oracle fit MODEL.dat LIST [REPS]     LIST lines "PGM left top right bottom" (dlib rectangle,
//                                           inclusive). Loads the .dat with dlib::deserialize, runs
//                                           dlib::shape_predictor on each grey image and box and
//                                           prints "pts x0 y0 ... x67 y67" per line; then
//                                           "load_ms X" and, if REPS > 0, "us_per_face_pass X" and
//                                           "us_per_face_warm X" (see below; one thread).
#include <dlib/image_processing.h>
#include <dlib/serialize.h>
#include <opencv2/imgcodecs.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

static bool read_pgm(const std::string &path, dlib::array2d<unsigned char> &img)
{
    std::ifstream f(path, std::ios::binary);
    std::string magic;
    long w = 0, h = 0, maxv = 0;
    if (!(f >> magic >> w >> h >> maxv) || magic != "P5" || maxv != 255 || w < 1 || h < 1)
        return false;
    f.get();
    img.set_size(h, w);
    for (long y = 0; y < h; y++)
        if (!f.read(reinterpret_cast<char *>(&img[y][0]), w))
            return false;
    return true;
}

// Grey as dlib computes it for an RGB image (pixel.h: (r + g + b) / 3, truncated), from OpenCV's
// colour decode; a grey file (LFPW PNGs may be) stays as it is.
static int decode(const char *out, const char *in)
{
    cv::Mat c = cv::imread(in, cv::IMREAD_UNCHANGED);
    if (c.empty() || c.depth() != CV_8U) {
        std::fprintf(stderr, "lm_oracle: cannot decode %s as 8-bit\n", in);
        return 1;
    }
    cv::Mat g(c.rows, c.cols, CV_8UC1);
    for (int y = 0; y < c.rows; y++)
        for (int x = 0; x < c.cols; x++) {
            const unsigned char *p = c.ptr<unsigned char>(y) + (size_t)x * c.channels();
            g.at<unsigned char>(y, x) = c.channels() >= 3 ? (unsigned char)((p[0] + p[1] + p[2]) / 3) : p[0];
        }
    std::FILE *f = std::fopen(out, "wb");
    if (!f)
        return 1;
    std::fprintf(f, "P5\n%d %d\n255\n", g.cols, g.rows);
    for (int y = 0; y < g.rows; y++)
        std::fwrite(g.ptr<unsigned char>(y), 1, (size_t)g.cols, f);
    return std::fclose(f) == 0 ? 0 : 1;
}

struct face_case { std::string pgm; long l, t, r, b; };

static int fit(const char *model, const char *list, int reps)
{
    auto t0 = std::chrono::steady_clock::now();
    dlib::shape_predictor sp;
    try {
        dlib::deserialize(model) >> sp;
    } catch (std::exception &e) {
        std::fprintf(stderr, "lm_oracle: %s: %s\n", model, e.what());
        return 1;
    }
    double load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::ifstream lf(list);
    std::vector<face_case> cases;
    std::string line;
    while (std::getline(lf, line)) {
        std::istringstream ss(line);
        face_case c;
        if (ss >> c.pgm >> c.l >> c.t >> c.r >> c.b)
            cases.push_back(c);
    }
    std::vector<dlib::array2d<unsigned char>> imgs(cases.size());
    for (size_t i = 0; i < cases.size(); i++)
        if (!read_pgm(cases[i].pgm, imgs[i])) {
            std::fprintf(stderr, "lm_oracle: bad PGM %s\n", cases[i].pgm.c_str());
            return 1;
        }
    for (size_t i = 0; i < cases.size(); i++) {
        dlib::full_object_detection d = sp(imgs[i], dlib::rectangle(cases[i].l, cases[i].t, cases[i].r, cases[i].b));
        std::printf("pts");
        for (unsigned long k = 0; k < d.num_parts(); k++)
            std::printf(" %ld %ld", d.part(k).x(), d.part(k).y());
        std::printf("\n");
    }
    std::printf("load_ms %.1f\n", load_ms);
    if (reps > 0 && !cases.empty()) {
        // Two statistics, both robust against other processes on a shared machine:
        //  pass: the best of REPS passes over all faces, per face (the model streams from DRAM);
        //  warm: per face the best of REPS runs on that face, averaged (its leaves are cached).
        long sink = 0;
        double best_pass = 1e30, warm = 0;
        for (int r = 0; r < reps; r++) {
            auto t1 = std::chrono::steady_clock::now();
            for (size_t i = 0; i < cases.size(); i++)
                sink += sp(imgs[i], dlib::rectangle(cases[i].l, cases[i].t, cases[i].r, cases[i].b)).part(30).x();
            double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t1).count();
            best_pass = us < best_pass ? us : best_pass;
        }
        for (size_t i = 0; i < cases.size(); i++) {
            double best = 1e30;
            for (int r = 0; r < reps; r++) {
                auto t1 = std::chrono::steady_clock::now();
                sink += sp(imgs[i], dlib::rectangle(cases[i].l, cases[i].t, cases[i].r, cases[i].b)).part(30).x();
                double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t1).count();
                best = us < best ? us : best;
            }
            warm += best;
        }
        std::printf("us_per_face_pass %.2f\nus_per_face_warm %.2f\nsink %ld\n",
                    best_pass / (double)cases.size(), warm / (double)cases.size(), sink);
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc == 4 && std::string(argv[1]) == "decode")
        return decode(argv[2], argv[3]);
    if ((argc == 4 || argc == 5) && std::string(argv[1]) == "fit")
        return fit(argv[2], argv[3], argc == 5 ? std::atoi(argv[4]) : 0);
    std::fprintf(stderr, "usage: lm_oracle decode OUT.pgm IN | lm_oracle fit MODEL.dat LIST [REPS]\n");
    return 2;
}
