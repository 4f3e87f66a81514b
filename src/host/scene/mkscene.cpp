/* SPDX-License-Identifier: Apache-2.0 */
// mkscene.cpp — builds the synthetic scenes that `make run` and the tests replay: a real photograph
// (the default: skimage's astronaut.png, taken out of python3-skimage's .deb by src/host/scene/
// default-capture.sh) placed in a 640x480 frame, plus a synthetic depth surface (face, head, torso,
// wall, the IR shadow a Kinect shows beside foreground edges) in the depth camera's own
// coordinates, so that registering the depth onto the RGB image with the capture's calibration
// lines the head up with the face in the photograph.
//
// usage: avb-mkscene PHOTO OUTDIR [--script FILE] [--frames N] [--grid 4] [--pts FILE]
//                    [--face-mm Z] [--truth FILE] [--models DIR] [--basis FILE]
// The face is the canonical face mesh of the blendshape basis (build/basis/face.avbs) fitted to
// the photograph's 68 landmarks (our landmark model, build/models, or --pts: an iBUG .pts file of
// the photograph): its size in pixels against its size in mm gives the distance, so depth,
// landmarks and pose are consistent (src/host/scene/scene_face.hpp has the model).
// Without --script: N frames (default 30) of a slow side-to-side sway, a loop; --grid 4 puts four
// people (the photograph four times, in a 2x2 grid, each moving on its own phase) in the frame.
// With --script (src/host/scene/scene_script.h; the default scene's is src/host/scene/default.script): the
// face makes the scripted expressions (basis weights) and head turns; every frame's photograph is
// warped with the deformed, posed mesh and the depth is rendered from the same mesh, and
// OUTDIR/truth.csv (or --truth) gets one row per frame: frame (1-based), timestamp_s, the weight
// of every scripted target, yaw_deg, pitch_deg, roll_deg, x_0..x_67, y_0..y_67 (the projected
// landmark vertices, RGB pixels of the 640x480 frame).
// --face-mm Z scales the photograph so that the face is Z mm away and centres it in the frame.
// Writes OUTDIR/INDEX.txt with r-NNN.ppm (P6 640x480) and d-NNN.pgm (fakenect P5 640x480 65535,
// raw 11-bit, host-endian) and OUTDIR/scene.txt (face box and head distance per frame).
// OpenCV decodes the photograph, finds the face in it and warps it (a build-time tool).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>
#include "scene_face.hpp"
extern "C" {
#include "blend/blend_basis.h"
#include "capture/cap_synth.h"
#include "detect/detect.h"
#include "faces/faces.h"
#include "kinect/kin_reg.h"
#include "landmarks/landmarks.h"
#include "scene_script.h"
}

namespace {
const int W = 640, H = 480;
const int WALL_MM = 2600;

// One person: the detector box of the face (cx, cy, fw, fh, px), the depth of the landmarks'
// centroid, where the person's cell ends, and the face surface rendered from the canonical mesh
// (photo coordinates, 0 = not the face) placed at (ox, oy) in the frame.
struct scene_params {
    double cx, cy, fw, fh, z_head, y_end;
    const std::vector<float> *face_mm;
    int ox, oy, map_w, map_h;
};

// Depth in mm of one person at RGB pixel (x, y), WALL_MM where the person is not.
double person_mm(const scene_params &p, double x, double y)
{
    double hx = (x - p.cx) / (0.62 * p.fw), hy = (y - p.cy) / (0.80 * p.fh);
    double r2 = hx * hx + hy * hy;
    double z = WALL_MM;
    // torso: a rounded slab below the head, 120 mm behind the face plane
    double tx = (x - p.cx) / (1.9 * p.fw), ty = y - (p.cy + 1.0 * p.fh + 0.9 * p.fh * tx * tx);
    if (ty > 0 && y < p.y_end && tx * tx < 1.0) z = p.z_head + 120.0 + 60.0 * tx * tx;   // shoulders slope away
    double nk = (x - p.cx) / (0.45 * p.fw);                                 // neck
    if (y > p.cy && y < p.cy + 1.3 * p.fh && nk * nk < 1.0) z = std::min(z, p.z_head + 60.0);
    if (r2 < 1.0) {
        // ellipsoidal head (hair, ears, forehead) just behind the face surface
        double zh = p.z_head + 30.0 + 70.0 - 70.0 * std::sqrt(1.0 - r2);
        if (zh < z) z = zh;
    }
    int mx = (int)std::lround(x) - p.ox, my = (int)std::lround(y) - p.oy;
    if (p.face_mm && mx >= 0 && my >= 0 && mx < p.map_w && my < p.map_h) {
        float fm = (*p.face_mm)[(size_t)my * p.map_w + mx];
        if (fm > 0 && fm < z) z = fm;                                     // the face itself
    }
    return z;
}

// The nearest surface of the scene at RGB pixel (x, y).
double scene_mm(const std::vector<scene_params> &people, double x, double y)
{
    double z = WALL_MM;
    for (const scene_params &p : people) z = std::min(z, person_mm(p, x, y));
    return z;
}

int write_ppm(const std::string &path, const cv::Mat &bgr)
{
    FILE *f = fopen(path.c_str(), "wb");
    if (!f) { fprintf(stderr, "avb-mkscene: %s: %s\n", path.c_str(), strerror(errno)); return -1; }
    fprintf(f, "P6 %d %d 255\n", W, H);
    std::vector<unsigned char> row(W * 3);
    for (int y = 0; y < H; y++) {
        const cv::Vec3b *s = bgr.ptr<cv::Vec3b>(y);
        for (int x = 0; x < W; x++) { row[3 * x] = s[x][2]; row[3 * x + 1] = s[x][1]; row[3 * x + 2] = s[x][0]; }
        fwrite(row.data(), 1, row.size(), f);
    }
    return fclose(f) == 0 ? 0 : -1;
}

int write_pgm16(const std::string &path, const std::vector<uint16_t> &px)
{
    FILE *f = fopen(path.c_str(), "wb");
    if (!f) { fprintf(stderr, "avb-mkscene: %s: %s\n", path.c_str(), strerror(errno)); return -1; }
    fprintf(f, "P5 %d %d 65535\n", W, H);   // fakenect: host-endian 16-bit, not standard PGM
    fwrite(px.data(), 2, px.size(), f);
    return fclose(f) == 0 ? 0 : -1;
}

// Frame f as out/r-FFF.ppm and out/d-FFF.pgm, both named in the index, video first.
int write_frame_pair(const std::string &out, int f, const cv::Mat &bgr, const std::vector<uint16_t> &depth, FILE *idx)
{
    char name[64];
    snprintf(name, sizeof name, "r-%03d.ppm", f);
    if (write_ppm(out + "/" + name, bgr)) return -1;
    fprintf(idx, "%s\n", name);
    snprintf(name, sizeof name, "d-%03d.pgm", f);
    if (write_pgm16(out + "/" + name, depth)) return -1;
    fprintf(idx, "%s\n", name);
    return 0;
}

// iBUG .pts: "version: 1", "n_points: 68", "{", 68 lines "x y" (1-based pixels), "}".
int read_pts(const char *path, double *x, double *y)
{
    FILE *f = fopen(path, "r");
    if (!f) { fprintf(stderr, "avb-mkscene: %s: %s\n", path, strerror(errno)); return -1; }
    char line[256];
    int n = 0, ln = 0, in = 0;
    while (fgets(line, sizeof line, f)) {
        ln++;
        if (!in) { if (strchr(line, '{')) in = 1; continue; }
        if (strchr(line, '}')) break;
        double a, b;
        if (sscanf(line, "%lf %lf", &a, &b) != 2 || n == 68) {
            fprintf(stderr, "avb-mkscene: %s:%d: expected \"x y\" (point %d of 68)\n", path, ln, n + 1);
            fclose(f);
            return -1;
        }
        x[n] = a - 1.0; y[n] = b - 1.0; n++;        // iBUG coordinates are 1-based
    }
    fclose(f);
    if (n != 68) { fprintf(stderr, "avb-mkscene: %s: %d points, 68 expected\n", path, n); return -1; }
    return 0;
}

// Our landmark model on img inside the dlib box made from a Haar box (x, y, w, h).
int fit_landmarks(const struct lm_model *lm, const struct det_model *dm, const cv::Mat &img, const cv::Rect &haar, double *x, double *y)
{
    struct det_box hb = { haar.x, haar.y, haar.width, haar.height, 0, 0 }, db;
    det_box_to_dlib(dm, &hb, &db);
    struct lm_box box = { db.x, db.y, db.x + db.w - 1, db.y + db.h - 1 };
    std::vector<uint8_t> avg((size_t)img.cols * img.rows);
    for (int r = 0; r < img.rows; r++)
        for (int c = 0; c < img.cols; c++) {
            const cv::Vec3b &px = img.at<cv::Vec3b>(r, c);
            avg[(size_t)r * img.cols + c] = (uint8_t)((px[0] + px[1] + px[2]) / 3);   // dlib's grey
        }
    struct lm_shape shape;
    const struct avb_grey g = { avg.data(), img.cols, img.rows, img.cols };
    if (lm_fit_fixed(lm, &g, &box, &shape)) return -1;
    for (int k = 0; k < 68; k++) { x[k] = shape.q8[k].x / 256.0; y[k] = shape.q8[k].y / 256.0; }
    return 0;
}

// A detector-like box around 68 landmarks (brows to chin, square), for photographs with .pts points.
cv::Rect box_of_points(const double *x, const double *y)
{
    double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
    for (int k = 0; k < 68; k++) { x0 = std::min(x0, x[k]); x1 = std::max(x1, x[k]); y0 = std::min(y0, y[k]); y1 = std::max(y1, y[k]); }
    double side = std::max(x1 - x0, y1 - y0) * 1.05, cx = (x0 + x1) / 2, cy = (y0 + y1) / 2 - 0.08 * side;
    return cv::Rect((int)std::lround(cx - side / 2), (int)std::lround(cy - side / 2), (int)std::lround(side), (int)std::lround(side));
}

// Copies img into frame with its top-left corner at (ox, oy), clipped to the frame and to clip.
void paste(cv::Mat &frame, const cv::Mat &img, int ox, int oy, const cv::Rect &clip)
{
    cv::Rect dst = cv::Rect(ox, oy, img.cols, img.rows) & clip & cv::Rect(0, 0, frame.cols, frame.rows);
    if (dst.area() > 0) img(cv::Rect(dst.x - ox, dst.y - oy, dst.width, dst.height)).copyTo(frame(dst));
}

// The depth camera: which scene point each depth pixel sees, and mm -> raw.
struct depth_cam {
    struct kin_calib calib;
    std::vector<uint16_t> mm_of_raw = std::vector<uint16_t>(2048);
    std::vector<int32_t> shift_q8 = std::vector<int32_t>(KIN_MM_MAX), x_q8 = std::vector<int32_t>(W * H);
    std::vector<int16_t> y_row = std::vector<int16_t>(W * H);
    std::vector<uint16_t> raw_of_mm = std::vector<uint16_t>(KIN_MM_MAX);
    unsigned seed = 12345;

    int init()
    {
        // the calibration every synthesised capture carries, in the driver's form
        const struct cap_kinect_calib *sc = &cap_kinect_1414_calib;
        kin_calib_from_values(&calib, sc->zero_plane, sc->reg, sc->pad, sc->const_shift);
        if (kin_reg_mm_table(&calib, mm_of_raw.data()) || kin_reg_shift_table(&calib, shift_q8.data())) {
            fprintf(stderr, "avb-mkscene: the synthesiser's calibration is not valid\n");
            return -1;
        }
        kin_reg_pixel_table(&calib.reg, x_q8.data(), y_row.data());
        // mm -> the raw value whose mm is closest (the raw->mm table is monotonic over valid raws)
        int raw = 0;
        for (int mm = 0; mm < KIN_MM_MAX; mm++) {
            while (raw < 2046 && (mm_of_raw[raw] == 0 || mm_of_raw[raw] < mm)) raw++;
            int best = raw;
            if (raw > 0 && mm_of_raw[raw - 1] && std::abs(mm_of_raw[raw - 1] - mm) < std::abs(mm_of_raw[raw] - mm)) best = raw - 1;
            raw_of_mm[mm] = (uint16_t)best;
        }
        return 0;
    }

    // Depth pixel (x, y) sees the scene point that registration sends to RGB pixel
    // ((x_q8 + shift(mm)) / 256, y): iterate on mm, since the shift depends on it.
    void render(const std::vector<scene_params> &people, std::vector<uint16_t> &depth)
    {
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                int i = y * W + x;
                double mm = WALL_MM, rx = x, ry = y;
                for (int it = 0; it < 4; it++) {
                    int m = (int)mm; if (m < 1) m = 1; if (m >= KIN_MM_MAX) m = KIN_MM_MAX - 1;
                    rx = (x_q8[i] + shift_q8[m]) / 256.0;
                    ry = y_row[i] - (double)calib.pad_start_lines;
                    mm = scene_mm(people, rx, ry);
                }
                // IR shadow: the projector sits beside the IR camera, so the wall just left of a
                // foreground edge gets no pattern (no reading, raw 2047).
                uint16_t raw = raw_of_mm[(int)std::min(mm, (double)KIN_MM_MAX - 1)];
                if (mm >= WALL_MM - 1 && scene_mm(people, rx + 12.0, ry) < WALL_MM - 200) raw = KIN_RAW_NONE;
                else {
                    seed = seed * 1103515245u + 12345u;                   // +-1 raw of sensor noise
                    int n = (int)((seed >> 16) % 3) - 1;
                    raw = (uint16_t)std::max(0, std::min(2046, raw + n));
                }
                depth[i] = raw;
            }
    }
};

int basis_has(void *ctx, const char *name)
{
    return blend_basis_find((const struct blend_basis *)ctx, name) >= 0;
}

struct options {
    const char *photo = nullptr, *script = nullptr, *pts = nullptr;
    std::string out, truth, models = "build/models", basis = "build/basis/face.avbs";
    int frames = 0, grid = 1;
    double face_mm = 0;
};

int parse_options(int argc, char **argv, options &o)
{
    if (argc < 3) return -1;
    o.photo = argv[1];
    o.out = argv[2];
    for (int a = 3; a < argc; a += 2) {
        if (a + 1 >= argc) { fprintf(stderr, "avb-mkscene: %s needs a value\n", argv[a]); return -1; }
        const char *k = argv[a], *v = argv[a + 1];
        if (!strcmp(k, "--frames")) o.frames = atoi(v);
        else if (!strcmp(k, "--grid")) o.grid = atoi(v);
        else if (!strcmp(k, "--models")) o.models = v;
        else if (!strcmp(k, "--basis")) o.basis = v;
        else if (!strcmp(k, "--script")) o.script = v;
        else if (!strcmp(k, "--pts")) o.pts = v;
        else if (!strcmp(k, "--truth")) o.truth = v;
        else if (!strcmp(k, "--face-mm")) o.face_mm = atof(v);
        else { fprintf(stderr, "avb-mkscene: unknown option %s\n", k); return -1; }
    }
    if (o.frames < 0 || o.frames > 1000) { fprintf(stderr, "avb-mkscene: --frames must be 1..1000\n"); return -1; }
    if (o.grid != 1 && o.grid != 4) { fprintf(stderr, "avb-mkscene: --grid must be 1 or 4\n"); return -1; }
    if (o.grid == 4 && (o.script || o.face_mm > 0)) { fprintf(stderr, "avb-mkscene: --grid 4 takes no --script or --face-mm\n"); return -1; }
    if (o.face_mm != 0 && !(o.face_mm >= 500 && o.face_mm <= 2000)) { fprintf(stderr, "avb-mkscene: --face-mm must be 500..2000\n"); return -1; }
    if (o.truth.empty()) o.truth = o.out + "/truth.csv";
    return 0;
}
} // namespace

int main(int argc, char **argv)
{
    options o;
    if (parse_options(argc, argv, o)) {
        fprintf(stderr, "usage: avb-mkscene PHOTO OUTDIR [--script FILE] [--frames N] [--grid 4] [--pts FILE] [--face-mm Z]\n"
                        "                   [--truth FILE.csv] [--models DIR] [--basis FILE]\n");
        return 2;
    }
    const int grid = o.grid;
    const std::string out = o.out;
    cv::Mat photo = cv::imread(o.photo, cv::IMREAD_COLOR);
    if (photo.empty()) { fprintf(stderr, "avb-mkscene: %s: cannot decode the image\n", o.photo); return 1; }

    // the basis (the face mesh and its blendshapes), the landmark model and the detector's box rule
    size_t lm_bytes = 0;
    std::string lm_path = o.models + "/" FACES_LM_MODEL, det_path = o.models + "/" FACES_DET_MODEL;
    if (lm_model_arena_bytes(lm_path.c_str(), &lm_bytes)) return 1;
    std::vector<uint8_t> arena_mem(lm_bytes + (8u << 20));
    struct avb_arena arena;
    avb_arena_init(&arena, "mkscene", arena_mem.data(), arena_mem.size());
    struct blend_basis basis;
    struct lm_model *lm;
    struct det_model *dm;
    if (blend_basis_load(&arena, o.basis.c_str(), &basis)) return 1;
    if (lm_model_load(lm_path.c_str(), &arena, &lm) || det_model_load_file(det_path.c_str(), &arena, &dm)) return 1;
    struct ss_script script;
    memset(&script, 0, sizeof script);
    if (o.script && ss_load(&script, o.script, basis_has, &basis)) return 1;
    int frames = o.frames ? o.frames : o.script ? ss_frames(&script) : 30;

    // Scale the photograph to the frame height (a cell's in a grid).
    const int cell_w = grid == 4 ? W / 2 : W, cell_h = grid == 4 ? H / 2 : H;
    // In a grid each photograph is 88% of its cell high and sits at the cell's bottom, so the top
    // row's heads keep clear of the frame's top rows, where registration maps no depth.
    const int photo_h = grid == 4 ? cell_h * 88 / 100 : cell_h, top = cell_h - photo_h;
    cv::Mat scaled;
    double scale = (double)photo_h / photo.rows;
    cv::resize(photo, scaled, cv::Size((int)std::lround(photo.cols * scale), photo_h), 0, 0, cv::INTER_AREA);

    // The photograph's 68 points: the .pts file, or our landmark model in the Haar detector's box.
    double lx[68], ly[68];
    cv::Rect face;
    if (o.pts) {
        if (read_pts(o.pts, lx, ly)) return 1;
        for (int k = 0; k < 68; k++) { lx[k] = (lx[k] + 0.5) * scale - 0.5; ly[k] = (ly[k] + 0.5) * scale - 0.5; }
        face = box_of_points(lx, ly);
    } else {
        const char *cascade = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_alt2.xml";
        cv::CascadeClassifier cc;
        if (!cc.load(cascade)) { fprintf(stderr, "avb-mkscene: %s: cannot load (package opencv-data)\n", cascade); return 1; }
        cv::Mat grey;
        cv::cvtColor(scaled, grey, cv::COLOR_BGR2GRAY);
        std::vector<cv::Rect> faces;
        cc.detectMultiScale(grey, faces, 1.1, 3, 0, cv::Size(photo_h / 8, photo_h / 8));
        if (faces.empty()) { fprintf(stderr, "avb-mkscene: %s: no face found in the photograph\n", o.photo); return 1; }
        face = faces[0];
        for (const cv::Rect &r : faces) if (r.area() > face.area()) face = r;
        if (fit_landmarks(lm, dm, scaled, face, lx, ly)) return 1;
    }
    sf_face sf;
    if (sf_fit(sf, &basis, lx, ly)) return 1;
    // placement: the photograph centred in the frame (its cell), or scaled so the face is at --face-mm
    int ox = (cell_w - scaled.cols) / 2, oy = top;
    double photo_scale = scale;
    if (o.face_mm > 0) {
        double k = sf.z0 / o.face_mm;
        cv::Mat big;
        cv::resize(photo, big, cv::Size((int)std::lround(photo.cols * scale * k), (int)std::lround(photo.rows * scale * k)), 0, 0,
                   k * scale < 1 ? cv::INTER_AREA : cv::INTER_CUBIC);
        scaled = big;
        photo_scale = scale * k;
        face = cv::Rect((int)std::lround(face.x * k), (int)std::lround(face.y * k), (int)std::lround(face.width * k), (int)std::lround(face.height * k));
        if (o.pts) {
            for (int k2 = 0; k2 < 68; k2++) { lx[k2] = (lx[k2] + 0.5) * k - 0.5; ly[k2] = (ly[k2] + 0.5) * k - 0.5; }
        } else if (fit_landmarks(lm, dm, scaled, face, lx, ly)) return 1;
        if (sf_fit(sf, &basis, lx, ly)) return 1;
        ox = (int)std::lround(W / 2.0 - (face.x + face.width / 2.0));
        oy = (int)std::lround(0.42 * H - (face.y + face.height / 2.0));
    }
    const double z_head = sf.z0;
    {   // the fit, for checks: photograph pixel (x, y) is at frame ((x + 0.5) * photo_scale - 0.5 + ox, ... + oy)
        FILE *ff = fopen((out + "/fit.txt").c_str(), "w");
        if (!ff) { fprintf(stderr, "avb-mkscene: %s/fit.txt: %s\n", out.c_str(), strerror(errno)); return 1; }
        fprintf(ff, "s_px_per_mm %.6f\nphi_deg %.4f\nz0_mm %.2f\nphoto_scale %.6f\nox %d\noy %d\nsimilarity_rms_px %.3f\n",
                sf.s, sf.phi * 180.0 / M_PI, sf.z0, photo_scale, ox, oy, sf.fit_rms_px);
        fclose(ff);
    }

    depth_cam cam;
    if (cam.init()) return 1;
    FILE *idx = fopen((out + "/INDEX.txt").c_str(), "w");
    FILE *truth = fopen((out + "/scene.txt").c_str(), "w");
    if (!idx || !truth) { fprintf(stderr, "avb-mkscene: %s: cannot write (does the directory exist?)\n", out.c_str()); return 1; }
    fprintf(truth, "# frame face_x face_y face_w face_h head_mm (detector box in RGB pixels of the 640x480 frame; depth of the 68 landmarks' centroid; one line per person)\n");
    std::vector<uint16_t> depth(W * H);
    if (!o.script) {
        // the face surface once, in the photograph's coordinates; each frame places it
        sf_frame fr;
        sf_project(sf, nullptr, sf_pose{ 0, 0, 0 }, 0, 0, fr);
        cv::Mat fm(scaled.rows, scaled.cols, CV_32F);
        sf_raster(sf, fr, fm, nullptr, nullptr);
        std::vector<float> face_map(fm.begin<float>(), fm.end<float>());
        for (int f = 0; f < frames; f++) {
            cv::Mat frame(H, W, CV_8UC3, cv::Scalar(92, 84, 78));          // plain grey-blue backdrop
            std::vector<scene_params> people;
            // One person per cell, each swaying side to side on its own phase (40 px at full frame).
            for (int c = 0; c < grid; c++) {
                int cx0 = (c % 2) * cell_w * (grid == 4), cy0 = (c / 2) * cell_h * (grid == 4);
                double phase = 2.0 * M_PI * (f / (double)frames + c / 4.0);
                int off = cx0 + ox + (int)std::lround(40.0 * cell_h / H * std::sin(phase)), offy = cy0 + oy;
                paste(frame, scaled, off, offy, cv::Rect(cx0, cy0, cell_w, cell_h));
                people.push_back({ face.x + off + face.width / 2.0, offy + face.y + face.height / 2.0,
                                   (double)face.width, (double)face.height, z_head, (double)(cy0 + cell_h),
                                   &face_map, off, offy, scaled.cols, scaled.rows });
                fprintf(truth, "%d %d %d %d %d %.0f\n", f, face.x + off, offy + face.y, face.width, face.height, z_head);
            }
            cam.render(people, depth);
            if (write_frame_pair(out, f, frame, depth, idx)) return 1;
        }
    } else {
        FILE *gt = fopen(o.truth.c_str(), "w");
        if (!gt) { fprintf(stderr, "avb-mkscene: %s: %s\n", o.truth.c_str(), strerror(errno)); return 1; }
        std::vector<int> tcol;                                  // scripted targets, in script order
        fprintf(gt, "frame,timestamp_s");
        for (int c = 0; c < script.n_channels; c++)
            if (script.ch[c].kind == SS_TARGET) { tcol.push_back(c); fprintf(gt, ",%s", script.ch[c].name); }
        fprintf(gt, ",yaw_deg,pitch_deg,roll_deg");
        for (int k = 0; k < 68; k++) fprintf(gt, ",x_%d", k);
        for (int k = 0; k < 68; k++) fprintf(gt, ",y_%d", k);
        fprintf(gt, "\n");
        cv::Mat base(H, W, CV_8UC3, cv::Scalar(92, 84, 78)), frame, fm(H, W, CV_32F);
        paste(base, scaled, ox, oy, cv::Rect(0, 0, W, H));
        sf_frame fr0, fr;
        sf_project(sf, nullptr, sf_pose{ 0, 0, 0 }, ox, oy, fr0);
        std::vector<double> w(basis.n_targets);
        double max_err = 0;
        for (int k = 0; k < 68; k++) max_err = std::max(max_err, std::hypot(fr0.lm_x[k] - lx[k] - ox, fr0.lm_y[k] - ly[k] - oy));
        for (int f = 0; f < frames; f++) {
            double t = f / (double)script.fps;
            std::fill(w.begin(), w.end(), 0.0);
            for (int c : tcol) w[blend_basis_find(&basis, script.ch[c].name)] = ss_sample(&script.ch[c], t);
            sf_pose pose{ ss_value(&script, "yaw", t), ss_value(&script, "pitch", t), ss_value(&script, "roll", t) };
            sf_project(sf, w.data(), pose, ox, oy, fr);
            sf_warp(sf, fr0, fr, base, frame);
            sf_raster(sf, fr, fm, nullptr, nullptr);
            std::vector<float> face_map(fm.begin<float>(), fm.end<float>());
            double du = fr.centroid_u - fr0.centroid_u, dv = fr.centroid_v - fr0.centroid_v;
            std::vector<scene_params> people{ { face.x + ox + face.width / 2.0 + du, oy + face.y + face.height / 2.0 + dv,
                                                (double)face.width, (double)face.height, fr.centroid_z, (double)H, &face_map, 0, 0, W, H } };
            fprintf(truth, "%d %ld %ld %d %d %.0f\n", f, std::lround(face.x + ox + du), std::lround(oy + face.y + dv), face.width, face.height, fr.centroid_z);
            cam.render(people, depth);
            fprintf(gt, "%d,%.4f", f + 1, t);
            for (int c : tcol) fprintf(gt, ",%.4f", ss_sample(&script.ch[c], t));
            fprintf(gt, ",%.3f,%.3f,%.3f", pose.yaw_deg, pose.pitch_deg, pose.roll_deg + sf.phi * 180.0 / M_PI);
            for (int k = 0; k < 68; k++) fprintf(gt, ",%.3f", fr.lm_x[k]);
            for (int k = 0; k < 68; k++) fprintf(gt, ",%.3f", fr.lm_y[k]);
            fprintf(gt, "\n");
            if (write_frame_pair(out, f, frame, depth, idx)) return 1;
        }
        if (fclose(gt)) { fprintf(stderr, "avb-mkscene: %s: write failed\n", o.truth.c_str()); return 1; }
        fprintf(stderr, "avb-mkscene: %s: %d frames at %d fps, %d targets; neutral landmarks within %.3f px of the photograph's -> %s\n",
                o.script, frames, script.fps, (int)tcol.size(), max_err, o.truth.c_str());
        ss_free(&script);
    }
    fclose(idx);
    fclose(truth);
    fprintf(stderr, "avb-mkscene: %d frames, %d person(s), face %dx%d px at %.0f mm (similarity residual %.2f px, roll %.1f deg) -> %s\n",
            frames, grid, face.width, face.height, z_head, sf.fit_rms_px, sf.phi * 180.0 / M_PI, out.c_str());
    return 0;
}
