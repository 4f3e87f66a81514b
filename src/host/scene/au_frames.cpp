/* SPDX-License-Identifier: Apache-2.0 */
// au_frames.cpp — avb-au-frames: the video frames at the peaks of an AU estimate, as thumbnails.
//
// usage: avb-au-frames VIDEO ESTIMATE.csv OUTDIR [--columns C1,C2,...] [--face N] [--prefix NAME]
//                      [--height PX] [--md FILE] [--img-link DIR]
// ESTIMATE.csv is what `avatarbox run --input VIDEO --au-csv ESTIMATE.csv` wrote: its frame n is the
// n-th frame decoded from VIDEO (1-based) and its x_k, y_k landmarks are pixels of that frame as the
// loop saw it (scaled to fit 640x480, centred; src/host/input/input.h), so the video is decoded here
// through the same src/host/input.
// For each column (default AU01_r, AU02_r, AU04_r, AU12_r, AU25_r, AU26_r, AU45_r) the peak is the
// successful row of the face (default: the face with the most successful rows) whose centred 3-frame
// mean is highest (one-frame spikes do not win); ties go to the earliest. Its frame is cropped around
// the 68 landmarks (1.5 x their box, 4:5), scaled to --height px (default 200), the landmarks drawn,
// and written as OUTDIR/PREFIX_AUnn.png (PREFIX default au_peak). A column that never rises above 0
// has no peak and no picture.
// stdout: "fps F" (the video's rate), then one line per column:
//   "peak AU12_r frame 123 t 4.100 value 3.21 png OUTDIR/au_peak_AU12.png"  or  "peak AU12_r none".
// --md FILE: a Markdown table, one column per peak (picture, frame, time, and every column's value
// at that frame, the peaking one in bold); pictures linked as DIR/PREFIX_AUnn.png (--img-link,
// default OUTDIR).
// Exit status 0, or 2 with a message naming the file (line, column) or the option.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>
#include "au_tool.hpp"
extern "C" {
#include "au_csv.h"
#include "input/input.h"
}

namespace {
const char *const MAIN_AUS = "AU01_r,AU02_r,AU04_r,AU12_r,AU25_r,AU26_r,AU45_r";
const int W = 640, H = 480, N_PTS = 68;

// "AU12_r" -> "AU12"; other names unchanged, characters outside [A-Za-z0-9_] replaced.
std::string short_name(const std::string &c)
{
    std::string s = c.size() > 2 && c.compare(c.size() - 2, 2, "_r") == 0 ? c.substr(0, c.size() - 2) : c;
    for (char &ch : s) if (!isalnum((unsigned char)ch) && ch != '_') ch = '_';
    return s;
}

struct peak {
    std::string column, png;
    int col = -1, row = -1, frame = 0;
    double value = 0;
};
} // namespace

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: avb-au-frames VIDEO ESTIMATE.csv OUTDIR [--columns C1,C2,...] [--face N] [--prefix NAME]\n"
                        "       [--height PX] [--md FILE] [--img-link DIR]\n");
        return 2;
    }
    const char *video = argv[1], *outdir = argv[3], *md = nullptr;
    std::string prefix = "au_peak", link = outdir;
    std::vector<std::string> names = au_split(MAIN_AUS, ',');
    int face = -1, height = 200;
    for (int a = 4; a < argc; a += 2) {
        if (a + 1 >= argc) { fprintf(stderr, "avb-au-frames: %s needs a value\n", argv[a]); return 2; }
        const char *k = argv[a], *v = argv[a + 1];
        char *end;
        if (!strcmp(k, "--columns")) {
            names = au_split(v, ',');
            for (const std::string &c : names) if (c.empty()) { fprintf(stderr, "avb-au-frames: --columns '%s': an empty name\n", v); return 2; }
        } else if (!strcmp(k, "--face") || !strcmp(k, "--height")) {
            long x = strtol(v, &end, 10);
            const long lo = k[2] == 'f' ? 0 : 40, hi = k[2] == 'f' ? 1000000 : 1000;
            if (end == v || *end || x < lo || x > hi) { fprintf(stderr, "avb-au-frames: %s '%s': not a whole number in %ld..%ld\n", k, v, lo, hi); return 2; }
            (k[2] == 'f' ? face : height) = (int)x;
        } else if (!strcmp(k, "--prefix")) prefix = v;
        else if (!strcmp(k, "--md")) md = v;
        else if (!strcmp(k, "--img-link")) link = v;
        else { fprintf(stderr, "avb-au-frames: unknown option %s\n", k); return 2; }
    }
    struct au_table est;
    if (au_table_load(argv[2], &est)) return 2;
    int rc = 2;
    const int cf = au_table_col(&est, "frame"), fid = au_table_col(&est, "face_id"), ok = au_table_col(&est, "success");
    const int cx0 = au_table_col(&est, "x_0"), cy0 = au_table_col(&est, "y_0");
    std::vector<peak> peaks;
    std::vector<int> rows;            // the face's successful rows, in file order
    struct inp_source *src = nullptr;
    std::vector<uint8_t> rgb((size_t)W * H * 3);
    double fps = 0;
    if (cf < 0) { fprintf(stderr, "%s: no 'frame' column\n", est.path); goto done; }
    if (face < 0) face = au_busiest_face(est);
    for (const std::string &c : names) {
        peak p;
        p.column = c;
        if ((p.col = au_table_col(&est, c.c_str())) < 0) { fprintf(stderr, "%s: no column '%s' (--columns)\n", est.path, c.c_str()); goto done; }
        peaks.push_back(p);
    }
    for (int j = 0; j < est.n_rows; j++)
        if ((fid < 0 || au_table_at(&est, j, fid) == face) && (ok < 0 || au_table_at(&est, j, ok) != 0)) rows.push_back(j);
    if (rows.empty()) { fprintf(stderr, "%s: no successful row of face %d\n", est.path, face); goto done; }
    for (peak &p : peaks) {
        double best = 0;      // a peak must rise above 0
        for (size_t i = 0; i < rows.size(); i++) {
            double s = 0;
            int n = 0;
            const double f = au_table_at(&est, rows[i], cf);
            for (size_t k = i > 0 ? i - 1 : 0; k <= i + 1 && k < rows.size(); k++)
                if (std::fabs(au_table_at(&est, rows[k], cf) - f) <= 1) { s += au_table_at(&est, rows[k], p.col); n++; }
            if (s / n > best) { best = s / n; p.row = rows[i]; }
        }
        if (p.row >= 0) {
            p.frame = (int)au_table_at(&est, p.row, cf);
            p.value = au_table_at(&est, p.row, p.col);
            p.png = std::string(outdir) + "/" + prefix + "_" + short_name(p.column) + ".png";
        }
    }
    if (inp_open(video, W, H, &src)) { fprintf(stderr, "%s: cannot open the video\n", video); goto done; }
    {
        int last = 0, written = 0;
        for (const peak &p : peaks) last = std::max(last, p.frame);
        for (int n = 1; n <= last; n++) {
            const char *name = nullptr;
            int got = inp_next(src, rgb.data(), &name, &fps);
            if (got < 0) { fprintf(stderr, "%s: decoding frame %d failed\n", video, n); goto done; }
            if (got == 0) { fprintf(stderr, "%s: ends at frame %d, the estimate has a peak at frame %d (another video?)\n", video, n - 1, last); goto done; }
            for (const peak &p : peaks) {
                if (p.frame != n) continue;
                cv::Mat frame(H, W, CV_8UC3, rgb.data()), bgr;
                cv::cvtColor(frame, bgr, cv::COLOR_RGB2BGR);
                std::vector<cv::Point2d> pts;
                cv::Rect2d box(0, 0, W, H);
                if (cx0 >= 0 && cy0 >= 0 && cx0 + N_PTS <= est.n_cols && cy0 + N_PTS <= est.n_cols) {
                    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
                    for (int k = 0; k < N_PTS; k++) {
                        cv::Point2d q(au_table_at(&est, p.row, cx0 + k), au_table_at(&est, p.row, cy0 + k));
                        pts.push_back(q);
                        x0 = std::min(x0, q.x); x1 = std::max(x1, q.x); y0 = std::min(y0, q.y); y1 = std::max(y1, q.y);
                    }
                    // 1.5 x the landmark box, widened or heightened to 4:5, moved inside the frame
                    double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2 - 0.1 * (y1 - y0), bh = 1.5 * std::max(y1 - y0, (x1 - x0) * 1.25);
                    bh = std::max(40.0, std::min(bh, (double)H));
                    double bw = std::min(bh * 0.8, (double)W);
                    box = cv::Rect2d(std::max(0.0, std::min(W - bw, cx - bw / 2)), std::max(0.0, std::min(H - bh, cy - bh / 2)), bw, bh);
                }
                const double s = height / box.height;
                cv::Mat crop;
                cv::resize(bgr(cv::Rect((int)box.x, (int)box.y, (int)box.width, (int)box.height)), crop,
                           cv::Size((int)std::lround(box.width * s), height), 0, 0, cv::INTER_AREA);
                for (const cv::Point2d &q : pts)
                    cv::circle(crop, cv::Point2d((q.x - box.x) * s, (q.y - box.y) * s), 1, cv::Scalar(60, 230, 60), -1, cv::LINE_AA);
                char label[96];
                snprintf(label, sizeof label, "%s %.2f  #%d", short_name(p.column).c_str(), p.value, p.frame);
                cv::rectangle(crop, cv::Point(0, crop.rows - 16), cv::Point(crop.cols, crop.rows), cv::Scalar(0, 0, 0), -1);
                cv::putText(crop, label, cv::Point(3, crop.rows - 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
                if (!cv::imwrite(p.png, crop, { cv::IMWRITE_PNG_COMPRESSION, 9 })) { fprintf(stderr, "avb-au-frames: %s: cannot write\n", p.png.c_str()); goto done; }
                written++;
            }
        }
        if (fps <= 0) fps = 30;
        printf("fps %.3f\n", fps);
        for (const peak &p : peaks) {
            if (p.row < 0) printf("peak %s none\n", p.column.c_str());
            else printf("peak %s frame %d t %.3f value %.2f png %s\n", p.column.c_str(), p.frame, (p.frame - 1) / fps, p.value, p.png.c_str());
        }
        if (md) {
            FILE *f = fopen(md, "w");
            if (!f) { fprintf(stderr, "%s: %s\n", md, strerror(errno)); goto done; }
            std::vector<const peak *> shown;
            for (const peak &p : peaks) if (p.row >= 0) shown.push_back(&p);
            fprintf(f, "| peak of |");
            for (const peak *p : shown) fprintf(f, " %s |", short_name(p->column).c_str());
            fprintf(f, "\n|---|");
            for (size_t i = 0; i < shown.size(); i++) fprintf(f, "---|");
            fprintf(f, "\n| picture |");
            for (const peak *p : shown)
                fprintf(f, " ![%s at frame %d](%s/%s_%s.png) |", p->column.c_str(), p->frame, link.c_str(), prefix.c_str(), short_name(p->column).c_str());
            fprintf(f, "\n| frame, t |");
            for (const peak *p : shown) fprintf(f, " %d, %.2f s |", p->frame, (p->frame - 1) / fps);
            for (const peak &q : peaks) {
                fprintf(f, "\n| %s |", q.column.c_str());
                for (const peak *p : shown) {
                    double v = au_table_at(&est, p->row, q.col);
                    fprintf(f, p == &q ? " **%.2f** |" : " %.2f |", v);
                }
            }
            fprintf(f, "\n");
            if (fclose(f)) { fprintf(stderr, "%s: %s\n", md, strerror(errno)); goto done; }
        }
        fprintf(stderr, "avb-au-frames: face %d, %zu successful rows, %d pictures in %s\n", face, rows.size(), written, outdir);
        rc = 0;
    }
done:
    if (src) inp_close(src);
    au_table_free(&est);
    return rc;
}
