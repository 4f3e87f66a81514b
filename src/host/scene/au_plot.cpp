/* SPDX-License-Identifier: Apache-2.0 */
// au_plot.cpp — avb-au-plot: a PNG of the estimated AUs against the ground truth over time.
//
// usage: avb-au-plot TRUTH.csv ESTIMATE.csv OUT.png [--face N] [--offset K] [--width PX]
// One panel per scripted target (its primary estimate column, au_csv.h's mapping), 0..1 on the
// vertical axis (AUnn_r / 5), the commanded activation dashed and the estimate solid in the same
// colour, then a panel with the commanded head yaw and pitch (degrees, +/-45). An estimate of "-"
// (no column for that target) draws the truth alone. Time in seconds along the bottom.
// Exit status 0, or 2 with a message naming the file on bad input.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>
extern "C" {
#include "au_csv.h"
}

namespace {
const cv::Scalar COLOURS[] = { { 200, 80, 30 }, { 40, 140, 230 }, { 60, 170, 60 }, { 40, 40, 200 }, { 160, 60, 160 },
                               { 20, 160, 190 }, { 120, 120, 40 }, { 90, 90, 90 } };

void dashed(cv::Mat &img, const std::vector<cv::Point2d> &pts, const cv::Scalar &c)
{
    double run = 0;       // 6 px on, 4 px off along the curve
    for (size_t i = 1; i < pts.size(); i++) {
        cv::Point2d a = pts[i - 1], b = pts[i];
        double len = std::hypot(b.x - a.x, b.y - a.y);
        for (double s = 0; s < len;) {
            double phase = std::fmod(run, 10.0), step = std::min(len - s, phase < 6 ? 6 - phase : 10 - phase);
            if (phase < 6) {
                cv::Point2d p = a + (b - a) * (s / len), q = a + (b - a) * ((s + step) / len);
                cv::line(img, p, q, c, 1, cv::LINE_AA);
            }
            s += step;
            run += step;
            if (step <= 0) break;
        }
    }
}
} // namespace

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: avb-au-plot TRUTH.csv ESTIMATE.csv OUT.png [--face N] [--offset K] [--width PX]\n");
        return 2;
    }
    int face = 0, offset = 0, width = 1200;
    for (int a = 4; a < argc; a += 2) {
        if (a + 1 >= argc) { fprintf(stderr, "avb-au-plot: %s needs a value\n", argv[a]); return 2; }
        if (!strcmp(argv[a], "--face")) face = atoi(argv[a + 1]);
        else if (!strcmp(argv[a], "--offset")) offset = atoi(argv[a + 1]);
        else if (!strcmp(argv[a], "--width")) width = atoi(argv[a + 1]);
        else { fprintf(stderr, "avb-au-plot: unknown option %s\n", argv[a]); return 2; }
    }
    if (width < 300 || width > 8000) { fprintf(stderr, "avb-au-plot: --width must be 300..8000\n"); return 2; }
    struct au_table gt, est;
    if (au_table_load(argv[1], &gt)) return 2;
    if (au_table_load(argv[2], &est)) return 2;
    int first, end;
    const int ts = au_table_col(&gt, "timestamp_s"), cy = au_table_col(&gt, "yaw_deg"), cp = au_table_col(&gt, "pitch_deg");
    if (au_gt_targets(&gt, &first, &end) || gt.n_rows < 2) return 2;
    const int n = gt.n_rows;
    std::vector<int> row_of(n);
    if (au_align(&gt, &est, face, offset, row_of.data()) < 0) return 2;
    std::vector<au_pair> pairs(AU_MAX_PAIRS);
    int np = au_map_build(&gt, &est, pairs.data(), AU_MAX_PAIRS);
    std::vector<au_pair> prim;
    for (int k = 0; k < np; k++) if (pairs[k].primary) prim.push_back(pairs[k]);

    const int left = 150, right = 20, top = 30, panel_h = 90, gap = 14, bottom = 40;
    const int panels = (int)prim.size() + 1, h = top + panels * (panel_h + gap) + bottom;
    cv::Mat img(h, width, CV_8UC3, cv::Scalar(255, 255, 255));
    const double t0 = au_table_at(&gt, 0, ts), t1 = au_table_at(&gt, n - 1, ts);
    auto X = [&](double t) { return left + (width - left - right) * (t - t0) / (t1 - t0 > 0 ? t1 - t0 : 1); };
    char label[640];
    snprintf(label, sizeof label, "%s vs %s (dashed: commanded)", est.path, gt.path);
    cv::putText(img, label, cv::Point(10, 20), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    for (int p = 0; p < panels; p++) {
        int y0 = top + p * (panel_h + gap), y1 = y0 + panel_h;
        cv::rectangle(img, cv::Point(left, y0), cv::Point(width - right, y1), cv::Scalar(180, 180, 180));
        for (double t = std::ceil(t0); t <= t1; t += 1.0)
            cv::line(img, cv::Point2d(X(t), y0), cv::Point2d(X(t), y1), cv::Scalar(235, 235, 235));
        const cv::Scalar col = COLOURS[p % (sizeof COLOURS / sizeof COLOURS[0])];
        std::vector<cv::Point2d> cmd, e;
        if (p < (int)prim.size()) {
            const au_pair &q = prim[p];
            auto Y = [&](double v) { return y1 - panel_h * std::max(-0.1, std::min(1.1, v)) / 1.1; };
            for (int i = 0; i < n; i++) {
                double t = au_table_at(&gt, i, ts);
                double c = q.au ? au_activation(&gt, i, q.au, q.col_side) : au_table_at(&gt, i, q.gt_col);
                cmd.emplace_back(X(t), Y(c));
                if (q.est_col >= 0 && row_of[i] >= 0) e.emplace_back(X(t), Y(au_table_at(&est, row_of[i], q.est_col) * q.scale));
            }
            dashed(img, cmd, col);
            std::vector<cv::Point> ei;
            for (const cv::Point2d &pt : e) ei.emplace_back((int)std::lround(pt.x), (int)std::lround(pt.y));
            if (ei.size() > 1) cv::polylines(img, ei, false, col, 2, cv::LINE_AA);
            cv::putText(img, q.target, cv::Point(8, y0 + 30), cv::FONT_HERSHEY_SIMPLEX, 0.5, col, 1, cv::LINE_AA);
            snprintf(label, sizeof label, "%s%s", q.column, q.scale != 1.0 ? " /5" : "");
            cv::putText(img, label, cv::Point(8, y0 + 50), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
            cv::putText(img, "1", cv::Point(left - 14, (int)Y(1.0) + 4), cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0), 1);
            cv::putText(img, "0", cv::Point(left - 14, (int)Y(0.0) + 4), cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0), 1);
        } else {
            auto Y = [&](double v) { return (y0 + y1) / 2.0 - panel_h / 2.0 * std::max(-1.0, std::min(1.0, v / 45.0)); };
            std::vector<cv::Point2d> pitch;
            for (int i = 0; i < n; i++) {
                double t = au_table_at(&gt, i, ts);
                cmd.emplace_back(X(t), Y(au_table_at(&gt, i, cy)));
                pitch.emplace_back(X(t), Y(au_table_at(&gt, i, cp)));
            }
            dashed(img, cmd, COLOURS[0]);
            dashed(img, pitch, COLOURS[1]);
            cv::putText(img, "yaw (blue)", cv::Point(8, y0 + 30), cv::FONT_HERSHEY_SIMPLEX, 0.45, COLOURS[0], 1, cv::LINE_AA);
            cv::putText(img, "pitch (orange)", cv::Point(8, y0 + 50), cv::FONT_HERSHEY_SIMPLEX, 0.45, COLOURS[1], 1, cv::LINE_AA);
            cv::putText(img, "+45", cv::Point(left - 30, y0 + 10), cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0), 1);
            cv::putText(img, "-45", cv::Point(left - 30, y1), cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0), 1);
        }
    }
    for (double t = std::ceil(t0); t <= t1; t += 1.0) {
        snprintf(label, sizeof label, "%g", t);
        cv::putText(img, label, cv::Point2d(X(t) - 5, h - bottom + 18), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
    cv::putText(img, "t (s)", cv::Point(width / 2, h - 6), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    if (!cv::imwrite(argv[3], img)) { fprintf(stderr, "avb-au-plot: %s: cannot write\n", argv[3]); return 2; }
    fprintf(stderr, "avb-au-plot: %d panels, %d frames -> %s\n", panels, n, argv[3]);
    au_table_free(&gt);
    au_table_free(&est);
    return 0;
}
