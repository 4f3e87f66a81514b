/* SPDX-License-Identifier: Apache-2.0 */
// au_plot.cpp — avb-au-plot: a PNG of the estimated AUs over time, against the ground truth or alone.
//
// usage: avb-au-plot TRUTH.csv ESTIMATE.csv OUT.png [options]      estimate against the truth
//        avb-au-plot - ESTIMATE.csv OUT.png [options]              the estimate alone
// options: --face N (face_id; default: the face with the most successful rows), --offset K
//          (estimate frame = truth frame + K), --width PX (300..8000, default 1200),
//          --columns C1,C2,...  the estimate columns to draw (estimate alone: default AU01_r, AU02_r,
//                               AU04_r, AU12_r, AU25_r, AU26_r, AU45_r; with a truth: only the panels
//                               whose estimate column is listed),
//          --fps F              estimate alone: time = (frame - 1) / F (default: the timestamp column;
//                               `run --input` stamps processing time, not the video's),
//          --mark F[:LABEL],... estimate alone: a vertical line at frame F, labelled "LABEL #F"; a
//                               LABEL naming a drawn column (AU12_r, or AU12) marks that panel only.
// With a truth: one panel per scripted target (its primary estimate column, au_csv.h's mapping),
// 0..1 on the vertical axis (AUnn_r / 5), the commanded activation dashed and the estimate solid in
// the same colour, then a panel with the commanded head yaw and pitch (degrees, +/-45). An estimate
// of "-" (no column for that target) draws the truth alone.
// Estimate alone: one panel per column (AUnn_r on 0..5, other columns on 0..1), gaps where the face
// has no successful row, then the estimated head yaw and pitch (pose_Ry, pose_Rx, degrees, +/-45)
// when the estimate has them. Time in seconds along the bottom.
// Exit status 0, or 2 with a message naming the file (line, column) or the option on bad input.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>
#include "au_tool.hpp"
extern "C" {
#include "au_csv.h"
}

namespace {
const cv::Scalar COLOURS[] = { { 200, 80, 30 }, { 40, 140, 230 }, { 60, 170, 60 }, { 40, 40, 200 }, { 160, 60, 160 },
                               { 20, 160, 190 }, { 120, 120, 40 }, { 90, 90, 90 } };
const int N_COLOURS = sizeof COLOURS / sizeof COLOURS[0];
const char *const MAIN_AUS = "AU01_r,AU02_r,AU04_r,AU12_r,AU25_r,AU26_r,AU45_r";
const double PI = 3.14159265358979323846;

struct opts {
    int face = -1, offset = 0, width = 1200;
    double fps = 0;
    std::vector<std::string> columns;
    std::vector<std::pair<int, std::string>> marks;
};

// The page: panels stacked under a title line, time along the bottom.
struct page {
    int left = 150, right = 20, top = 30, panel_h = 90, gap = 14, bottom = 40;
    int width = 0, h = 0, panels = 0;
    double t0 = 0, t1 = 1;
    cv::Mat img;
    page(int w, int n, double a, double b) : width(w), panels(n), t0(a), t1(b > a ? b : a + 1)
    {
        h = top + panels * (panel_h + gap) + bottom;
        img = cv::Mat(h, width, CV_8UC3, cv::Scalar(255, 255, 255));
    }
    double X(double t) const { return left + (width - left - right) * (t - t0) / (t1 - t0); }
    int y0(int p) const { return top + p * (panel_h + gap); }
    int y1(int p) const { return y0(p) + panel_h; }
    // Grid step in seconds: 1, 2, 5, 10, ... so that at most about 20 lines fit.
    double step() const
    {
        double s = 1;
        for (int k = 0; (t1 - t0) / s > 20 && k < 30; k++) s *= (k % 3 == 1) ? 2.5 : 2;
        return s;
    }
    void frame(int p)
    {
        cv::rectangle(img, cv::Point(left, y0(p)), cv::Point(width - right, y1(p)), cv::Scalar(180, 180, 180));
        for (double t = std::ceil(t0 / step()) * step(); t <= t1; t += step())
            cv::line(img, cv::Point2d(X(t), y0(p)), cv::Point2d(X(t), y1(p)), cv::Scalar(235, 235, 235));
    }
    void text(const char *s, cv::Point at, double scale, const cv::Scalar &c)
    {
        cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
    }
    // The head-pose panel's labels: yaw and pitch in their colours, and the +-45 degree scale.
    void pose_labels(int p, const char *yaw, const char *pitch, double scale)
    {
        text(yaw, cv::Point(8, y0(p) + 30), scale, COLOURS[0]);
        text(pitch, cv::Point(8, y0(p) + 50), scale, COLOURS[1]);
        text("+45", cv::Point(left - 30, y0(p) + 10), 0.35, cv::Scalar(0, 0, 0));
        text("-45", cv::Point(left - 30, y1(p)), 0.35, cv::Scalar(0, 0, 0));
    }
    void time_axis()
    {
        char label[32];
        for (double t = std::ceil(t0 / step()) * step(); t <= t1; t += step()) {
            snprintf(label, sizeof label, "%g", t);
            text(label, cv::Point2d(X(t) - 5, h - bottom + 18), 0.4, cv::Scalar(0, 0, 0));
        }
        text("t (s)", cv::Point(width / 2, h - 6), 0.45, cv::Scalar(0, 0, 0));
    }
};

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

// Solid polylines, broken where a point is missing (NaN y).
void solid(cv::Mat &img, const std::vector<cv::Point2d> &pts, const cv::Scalar &c)
{
    std::vector<cv::Point> run;
    auto flush = [&]() {
        if (run.size() > 1) cv::polylines(img, run, false, c, 2, cv::LINE_AA);
        else if (run.size() == 1) cv::circle(img, run[0], 1, c, -1, cv::LINE_AA);
        run.clear();
    };
    for (const cv::Point2d &p : pts) {
        if (std::isnan(p.y)) { flush(); continue; }
        run.emplace_back((int)std::lround(p.x), (int)std::lround(p.y));
    }
    flush();
}

// Whether a --mark label names column c: "AU12_r" or "AU12" for AU12_r.
bool marks_panel(const std::string &label, const std::string &c)
{
    return label == c || (c.size() > 2 && c.compare(c.size() - 2, 2, "_r") == 0 && label == c.substr(0, c.size() - 2));
}

// PNG at the highest compression: the figures are committed.
bool write_png(const char *path, const cv::Mat &img)
{
    return cv::imwrite(path, img, { cv::IMWRITE_PNG_COMPRESSION, 9 });
}

int usage()
{
    fprintf(stderr, "usage: avb-au-plot TRUTH.csv|- ESTIMATE.csv OUT.png [--face N] [--offset K] [--width PX]\n"
                    "       [--columns C1,C2,...] [--fps F] [--mark FRAME[:LABEL],...]\n");
    return 2;
}

// A whole-string number; 0 or -1 with a message naming the option.
int number(const char *opt, const char *s, double lo, double hi, double *v)
{
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    if (end == s || *end || errno || !(x >= lo && x <= hi)) {
        fprintf(stderr, "avb-au-plot: %s '%s': not a number in %g..%g\n", opt, s, lo, hi);
        return -1;
    }
    *v = x;
    return 0;
}

int parse(int argc, char **argv, opts *o)
{
    for (int a = 4; a < argc; a += 2) {
        if (a + 1 >= argc) { fprintf(stderr, "avb-au-plot: %s needs a value\n", argv[a]); return -1; }
        const char *k = argv[a], *v = argv[a + 1];
        double x = 0;
        if (!strcmp(k, "--face")) { if (number(k, v, 0, 1e9, &x)) return -1; o->face = (int)x; }
        else if (!strcmp(k, "--offset")) { if (number(k, v, -1e6, 1e6, &x)) return -1; o->offset = (int)x; }
        else if (!strcmp(k, "--width")) { if (number(k, v, 300, 8000, &x)) return -1; o->width = (int)x; }
        else if (!strcmp(k, "--fps")) { if (number(k, v, 0.1, 1000, &x)) return -1; o->fps = x; }
        else if (!strcmp(k, "--columns")) {
            o->columns = au_split(v, ',');
            for (const std::string &c : o->columns)
                if (c.empty()) { fprintf(stderr, "avb-au-plot: --columns '%s': an empty name\n", v); return -1; }
        } else if (!strcmp(k, "--mark")) {
            for (const std::string &m : au_split(v, ',')) {
                size_t colon = m.find(':');
                std::string f = m.substr(0, colon);
                if (number(k, f.c_str(), 1, 1e9, &x)) return -1;
                o->marks.emplace_back((int)x, colon == std::string::npos ? f : m.substr(colon + 1));
            }
        } else { fprintf(stderr, "avb-au-plot: unknown option %s\n", k); return -1; }
    }
    return 0;
}

int plot_truth(const opts &o, const char *truth, const char *estimate, const char *out)
{
    struct au_table gt, est;
    if (au_table_load(truth, &gt)) return 2;
    if (au_table_load(estimate, &est)) { au_table_free(&gt); return 2; }
    int first, end, rc = 2;
    const int ts = au_table_col(&gt, "timestamp_s"), cy = au_table_col(&gt, "yaw_deg"), cp = au_table_col(&gt, "pitch_deg");
    const int face = o.face >= 0 ? o.face : au_busiest_face(est);
    std::vector<int> row_of(gt.n_rows > 0 ? gt.n_rows : 1);
    std::vector<au_pair> pairs(AU_MAX_PAIRS), prim;
    if (au_gt_targets(&gt, &first, &end) || cp < 0) goto done;
    if (gt.n_rows < 2) { fprintf(stderr, "%s: fewer than 2 frames\n", gt.path); goto done; }
    if (au_align(&gt, &est, face, o.offset, row_of.data()) < 0) goto done;
    {
        const int n = gt.n_rows, np = au_map_build(&gt, &est, pairs.data(), AU_MAX_PAIRS);
        for (int k = 0; k < np; k++) {
            if (!pairs[k].primary) continue;
            bool listed = o.columns.empty();
            for (const std::string &c : o.columns) listed = listed || c == pairs[k].column;
            if (listed) prim.push_back(pairs[k]);
        }
        page pg(o.width, (int)prim.size() + 1, au_table_at(&gt, 0, ts), au_table_at(&gt, n - 1, ts));
        char label[640];
        snprintf(label, sizeof label, "%s (face %d) vs %s (dashed: commanded)", est.path, face, gt.path);
        pg.text(label, cv::Point(10, 20), 0.45, cv::Scalar(0, 0, 0));
        for (int p = 0; p < pg.panels; p++) {
            const int y0 = pg.y0(p), y1 = pg.y1(p);
            pg.frame(p);
            const cv::Scalar col = COLOURS[p % N_COLOURS];
            std::vector<cv::Point2d> cmd, e;
            if (p < (int)prim.size()) {
                const au_pair &q = prim[p];
                auto Y = [&](double v) { return y1 - pg.panel_h * std::max(-0.1, std::min(1.1, v)) / 1.1; };
                for (int i = 0; i < n; i++) {
                    double t = au_table_at(&gt, i, ts);
                    double c = q.au ? au_activation(&gt, i, q.au, q.col_side) : au_table_at(&gt, i, q.gt_col);
                    cmd.emplace_back(pg.X(t), Y(c));
                    if (q.est_col >= 0)
                        e.emplace_back(pg.X(t), row_of[i] >= 0 ? Y(au_table_at(&est, row_of[i], q.est_col) * q.scale) : NAN);
                }
                dashed(pg.img, cmd, col);
                solid(pg.img, e, col);
                pg.text(q.target, cv::Point(8, y0 + 30), 0.5, col);
                snprintf(label, sizeof label, "%s%s", q.column, q.scale != 1.0 ? " /5" : "");
                pg.text(label, cv::Point(8, y0 + 50), 0.4, cv::Scalar(80, 80, 80));
                pg.text("1", cv::Point(pg.left - 14, (int)Y(1.0) + 4), 0.35, cv::Scalar(0, 0, 0));
                pg.text("0", cv::Point(pg.left - 14, (int)Y(0.0) + 4), 0.35, cv::Scalar(0, 0, 0));
            } else {
                auto Y = [&](double v) { return (y0 + y1) / 2.0 - pg.panel_h / 2.0 * std::max(-1.0, std::min(1.0, v / 45.0)); };
                std::vector<cv::Point2d> pitch;
                for (int i = 0; i < n; i++) {
                    double t = au_table_at(&gt, i, ts);
                    cmd.emplace_back(pg.X(t), Y(au_table_at(&gt, i, cy)));
                    pitch.emplace_back(pg.X(t), Y(au_table_at(&gt, i, cp)));
                }
                dashed(pg.img, cmd, COLOURS[0]);
                dashed(pg.img, pitch, COLOURS[1]);
                pg.pose_labels(p, "yaw (blue)", "pitch (orange)", 0.45);
            }
        }
        pg.time_axis();
        if (!write_png(out, pg.img)) { fprintf(stderr, "avb-au-plot: %s: cannot write\n", out); goto done; }
        fprintf(stderr, "avb-au-plot: %d panels, %d frames, face %d -> %s\n", pg.panels, n, face, out);
        rc = 0;
    }
done:
    au_table_free(&gt);
    au_table_free(&est);
    return rc;
}

int plot_estimate(const opts &o, const char *estimate, const char *out)
{
    struct au_table est;
    if (au_table_load(estimate, &est)) return 2;
    int rc = 2;
    const int cf = au_table_col(&est, "frame"), fid = au_table_col(&est, "face_id"), ok = au_table_col(&est, "success");
    const int cts = au_table_col(&est, "timestamp"), cry = au_table_col(&est, "pose_Ry"), crx = au_table_col(&est, "pose_Rx");
    const int face = o.face >= 0 ? o.face : au_busiest_face(est);
    std::vector<std::string> names = o.columns.empty() ? au_split(MAIN_AUS, ',') : o.columns;
    std::vector<int> cols, rows;      // the estimate's columns drawn; its rows of that face, in frame order
    if (cf < 0) { fprintf(stderr, "%s: no 'frame' column\n", est.path); goto done; }
    if (o.fps <= 0 && cts < 0) { fprintf(stderr, "%s: no 'timestamp' column (give --fps)\n", est.path); goto done; }
    for (const std::string &c : names) {
        int k = au_table_col(&est, c.c_str());
        if (k < 0) { fprintf(stderr, "%s: no column '%s' (--columns)\n", est.path, c.c_str()); goto done; }
        cols.push_back(k);
    }
    for (int j = 0; j < est.n_rows; j++) {
        if (fid >= 0 && au_table_at(&est, j, fid) != face) continue;
        if (!rows.empty() && au_table_at(&est, j, cf) <= au_table_at(&est, rows.back(), cf)) {
            fprintf(stderr, "%s: frame %.0f of face %d after frame %.0f (rows must come in frame order)\n", est.path,
                    au_table_at(&est, j, cf), face, au_table_at(&est, rows.back(), cf));
            goto done;
        }
        rows.push_back(j);
    }
    {
        int n_ok = 0;
        for (int j : rows) n_ok += ok < 0 || au_table_at(&est, j, ok) != 0;
        if (n_ok < 2) { fprintf(stderr, "%s: fewer than 2 successful rows of face %d\n", est.path, face); goto done; }
        auto T = [&](int j) { return o.fps > 0 ? (au_table_at(&est, j, cf) - 1) / o.fps : au_table_at(&est, j, cts); };
        auto good = [&](int j, int prev) {     // a point, or a gap before it (a frame missing or not successful)
            return (ok < 0 || au_table_at(&est, j, ok) != 0) && (prev < 0 || au_table_at(&est, j, cf) - au_table_at(&est, prev, cf) <= 1);
        };
        const bool pose = cry >= 0 && crx >= 0;
        page pg(o.width, (int)cols.size() + (pose ? 1 : 0), T(rows.front()), T(rows.back()));
        char label[640];
        snprintf(label, sizeof label, "%s, face %d: %d rows, %d successful", est.path, face, (int)rows.size(), n_ok);
        pg.text(label, cv::Point(10, 20), 0.45, cv::Scalar(0, 0, 0));
        for (int p = 0; p < pg.panels; p++) {
            const int y0 = pg.y0(p), y1 = pg.y1(p);
            pg.frame(p);
            // a mark labelled with a drawn column's name (AU12_r, or AU12 for it) goes in that panel
            // only; any other mark crosses every panel, labelled in the first
            for (const auto &m : o.marks) {
                bool named = false;
                for (const std::string &c : names) named = named || marks_panel(m.second, c);
                if (named && !(p < (int)cols.size() && marks_panel(m.second, names[p]))) continue;
                double x = pg.X(o.fps > 0 ? (m.first - 1) / o.fps : NAN);
                for (int j : rows) if (o.fps <= 0 && au_table_at(&est, j, cf) == m.first) x = pg.X(au_table_at(&est, j, cts));
                if (std::isnan(x)) continue;
                cv::line(pg.img, cv::Point2d(x, y0), cv::Point2d(x, y1), cv::Scalar(150, 150, 150), 1, cv::LINE_AA);
                if (named || p == 0) {
                    snprintf(label, sizeof label, "%s #%d", m.second.c_str(), m.first);
                    int base = 0, tw = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.35, 1, &base).width;
                    double lx = x + 3 + tw > pg.width - pg.right ? x - 3 - tw : x + 3;   // left of the line at the right edge
                    pg.text(label, cv::Point2d(lx, y0 + 11), 0.35, cv::Scalar(80, 80, 80));
                }
            }
            std::vector<cv::Point2d> e, e2;
            if (p < (int)cols.size()) {
                const int c = cols[p];
                const cv::Scalar col = COLOURS[p % N_COLOURS];
                const bool r05 = names[p].size() > 2 && names[p].compare(names[p].size() - 2, 2, "_r") == 0;
                const double top = r05 ? 5.0 : 1.0;
                auto Y = [&](double v) { return y1 - pg.panel_h * std::max(-0.1, std::min(1.1, v / top)) / 1.1; };
                double peak = -1e300;
                int peak_frame = 0, prev = -1;
                for (int j : rows) {
                    if (!good(j, prev)) e.emplace_back(pg.X(T(j)), NAN);
                    prev = j;
                    if (ok >= 0 && au_table_at(&est, j, ok) == 0) continue;
                    double v = au_table_at(&est, j, c);
                    e.emplace_back(pg.X(T(j)), Y(v));
                    if (v > peak) { peak = v; peak_frame = (int)au_table_at(&est, j, cf); }
                }
                solid(pg.img, e, col);
                pg.text(names[p].c_str(), cv::Point(8, y0 + 30), 0.5, col);
                snprintf(label, sizeof label, "max %.2f, frame %d", peak, peak_frame);
                pg.text(label, cv::Point(8, y0 + 50), 0.38, cv::Scalar(80, 80, 80));
                pg.text(r05 ? "5" : "1", cv::Point(pg.left - 14, (int)Y(top) + 4), 0.35, cv::Scalar(0, 0, 0));
                pg.text("0", cv::Point(pg.left - 14, (int)Y(0.0) + 4), 0.35, cv::Scalar(0, 0, 0));
            } else {
                auto Y = [&](double rad) { return (y0 + y1) / 2.0 - pg.panel_h / 2.0 * std::max(-1.0, std::min(1.0, rad * 180 / PI / 45.0)); };
                int prev = -1;
                for (int j : rows) {
                    if (!good(j, prev)) { e.emplace_back(pg.X(T(j)), NAN); e2.emplace_back(pg.X(T(j)), NAN); }
                    prev = j;
                    if (ok >= 0 && au_table_at(&est, j, ok) == 0) continue;
                    e.emplace_back(pg.X(T(j)), Y(au_table_at(&est, j, cry)));
                    e2.emplace_back(pg.X(T(j)), Y(au_table_at(&est, j, crx)));
                }
                cv::line(pg.img, cv::Point(pg.left, (y0 + y1) / 2), cv::Point(pg.width - pg.right, (y0 + y1) / 2), cv::Scalar(220, 220, 220));
                solid(pg.img, e, COLOURS[0]);
                solid(pg.img, e2, COLOURS[1]);
                pg.pose_labels(p, "yaw pose_Ry (blue)", "pitch pose_Rx (orange)", 0.4);
            }
        }
        pg.time_axis();
        if (!write_png(out, pg.img)) { fprintf(stderr, "avb-au-plot: %s: cannot write\n", out); goto done; }
        fprintf(stderr, "avb-au-plot: %d panels, %d rows of face %d -> %s\n", pg.panels, (int)rows.size(), face, out);
        rc = 0;
    }
done:
    au_table_free(&est);
    return rc;
}
} // namespace

int main(int argc, char **argv)
{
    if (argc < 4) return usage();
    opts o;
    if (parse(argc, argv, &o)) return 2;
    if (!strcmp(argv[1], "-")) {
        if (o.offset) { fprintf(stderr, "avb-au-plot: --offset needs a truth table\n"); return 2; }
        return plot_estimate(o, argv[2], argv[3]);
    }
    if (o.fps > 0 || !o.marks.empty()) { fprintf(stderr, "avb-au-plot: --fps and --mark are for the estimate alone (TRUTH -)\n"); return 2; }
    return plot_truth(o, argv[1], argv[2], argv[3]);
}
