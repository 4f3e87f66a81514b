// mkscene.cpp — builds the embedded default scene that `make run` replays: a real photograph from a
// Debian package (skimage's astronaut.png, taken out of python3-skimage's .deb by src/tools/
// default-capture.sh) placed in a 640x480 frame, plus a synthetic depth surface (head, torso, wall,
// the IR shadow a Kinect shows beside foreground edges) in the depth camera's own coordinates, so
// that registering the depth onto the RGB image with the capture's calibration lines the head up
// with the face in the photograph.
//
// usage: avb-mkscene PHOTO.png OUTDIR [--frames N] [--grid 4] [--models DIR] [--mesh DIR]
// The face surface is the canonical face mesh (MediaPipe's, from the basis build: build/mesh)
// fitted to the photograph's 68 landmarks (our landmark model, build/models): its size in pixels
// against its size in mm gives the distance, so depth, landmarks and pose are consistent.
// --grid 4 puts four people (the photograph four times, in a 2x2 grid, each moving on its own
// phase) in the frame, for the multi-face tests.
// writes OUTDIR/INDEX.txt with r-NNN.ppm (P6 640x480) and d-NNN.pgm (fakenect P5 640x480 65535,
// raw 11-bit, host-endian) for N frames of a slow side-to-side head motion (a loop), and
// OUTDIR/scene.txt with the ground truth (face box and head distance per frame).
// OpenCV is used here only to decode the photograph and find the face in it (a build-time tool).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>
extern "C" {
#include "capture/cap_synth.h"
#include "detect/detect.h"
#include "kinect/kin_reg.h"
#include "landmarks/landmarks.h"
}

namespace {
const int W = 640, H = 480;
const double FOCAL_PX = 525.0;      // Kinect v1 RGB focal length at 640x480 (common calibration)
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

// The canonical face mesh (build/mesh/face468.obj, mm, +y up, looking towards +z) and which of
// its vertices the 68 landmarks are (vtx68.txt).
struct mesh { std::vector<double> v; std::vector<int> f; int lm[68]; };

int load_mesh(const std::string &obj, const std::string &map, mesh &m)
{
    FILE *f = fopen(obj.c_str(), "r");
    if (!f) { fprintf(stderr, "avb-mkscene: %s: %s (made by the basis build)\n", obj.c_str(), strerror(errno)); return -1; }
    char line[512];
    while (fgets(line, sizeof line, f)) {
        double a, b, c;
        int i, j, k;
        if (line[0] == 'v' && line[1] == ' ' && sscanf(line + 2, "%lf %lf %lf", &a, &b, &c) == 3) { m.v.push_back(a); m.v.push_back(b); m.v.push_back(c); }
        else if (line[0] == 'f' && line[1] == ' ') {       // "f a b c", each "v" or "v/vt[/vn]"
            char *e = line + 2;
            i = (int)strtol(e, &e, 10); while (*e && *e != ' ') e++;
            j = (int)strtol(e, &e, 10); while (*e && *e != ' ') e++;
            k = (int)strtol(e, &e, 10);
            if (i > 0 && j > 0 && k > 0) { m.f.push_back(i - 1); m.f.push_back(j - 1); m.f.push_back(k - 1); }
        }
    }
    fclose(f);
    f = fopen(map.c_str(), "r");
    if (!f) { fprintf(stderr, "avb-mkscene: %s: %s\n", map.c_str(), strerror(errno)); return -1; }
    int n = 0, a, b;
    while (fgets(line, sizeof line, f))
        if (line[0] != '#' && sscanf(line, "%d %d", &a, &b) == 2 && a >= 0 && a < 68 && b >= 0 && b < (int)m.v.size() / 3) { m.lm[a] = b; n++; }
    fclose(f);
    if (n != 68 || m.f.empty()) { fprintf(stderr, "avb-mkscene: %s / %s: not a 68-landmark face mesh\n", obj.c_str(), map.c_str()); return -1; }
    return 0;
}

// Fits the mesh's inner landmarks (17..67, camera axes: x right, y down) to the photograph's by a 2D
// similarity (s px/mm, rotation, t), puts the landmarks' centroid at depth f / s (pinhole), and
// z-buffers the mesh's triangles into a depth map over the photograph. Returns that depth.
double render_face(const mesh &m, const struct lm_shape &shape, int w, int h, std::vector<float> &out)
{
    double mp[2] = { 0, 0 }, mq[2] = { 0, 0 }, mz = 0;
    int n = 0;
    for (int i = 17; i < 68; i++, n++) {
        const double *v = &m.v[3 * m.lm[i]];
        mp[0] += v[0]; mp[1] -= v[1]; mz -= v[2];
        mq[0] += shape.q8[i].x / 256.0; mq[1] += shape.q8[i].y / 256.0;
    }
    mp[0] /= n; mp[1] /= n; mq[0] /= n; mq[1] /= n; mz /= n;
    double a = 0, b = 0, var = 0;
    for (int i = 17; i < 68; i++) {
        const double *v = &m.v[3 * m.lm[i]];
        double px = v[0] - mp[0], py = -v[1] - mp[1], qx = shape.q8[i].x / 256.0 - mq[0], qy = shape.q8[i].y / 256.0 - mq[1];
        a += px * qx + py * qy; b += px * qy - py * qx; var += px * px + py * py;
    }
    double sc = std::sqrt(a * a + b * b) / var, c = a / std::sqrt(a * a + b * b), sn = b / std::sqrt(a * a + b * b);
    double z0 = FOCAL_PX / sc;
    size_t nv = m.v.size() / 3;
    std::vector<double> u(nv), vv(nv), zz(nv);
    for (size_t i = 0; i < nv; i++) {
        double x = m.v[3 * i] - mp[0], y = -m.v[3 * i + 1] - mp[1];
        u[i] = sc * (c * x - sn * y) + mq[0];
        vv[i] = sc * (sn * x + c * y) + mq[1];
        zz[i] = z0 + (-m.v[3 * i + 2] - mz);
    }
    out.assign((size_t)w * h, 0.0f);
    for (size_t t = 0; t + 2 < m.f.size(); t += 3) {
        int i0 = m.f[t], i1 = m.f[t + 1], i2 = m.f[t + 2];
        double x0 = std::floor(std::min({ u[i0], u[i1], u[i2] })), x1 = std::ceil(std::max({ u[i0], u[i1], u[i2] }));
        double y0 = std::floor(std::min({ vv[i0], vv[i1], vv[i2] })), y1 = std::ceil(std::max({ vv[i0], vv[i1], vv[i2] }));
        double den = (vv[i1] - vv[i2]) * (u[i0] - u[i2]) + (u[i2] - u[i1]) * (vv[i0] - vv[i2]);
        if (std::fabs(den) < 1e-9) continue;
        for (int y = std::max(0, (int)y0); y <= std::min(h - 1, (int)y1); y++)
            for (int x = std::max(0, (int)x0); x <= std::min(w - 1, (int)x1); x++) {
                double l0 = ((vv[i1] - vv[i2]) * (x - u[i2]) + (u[i2] - u[i1]) * (y - vv[i2])) / den;
                double l1 = ((vv[i2] - vv[i0]) * (x - u[i2]) + (u[i0] - u[i2]) * (y - vv[i2])) / den;
                double l2 = 1 - l0 - l1;
                if (l0 < 0 || l1 < 0 || l2 < 0) continue;
                float z = (float)(l0 * zz[i0] + l1 * zz[i1] + l2 * zz[i2]);
                float &o = out[(size_t)y * w + x];
                if (o == 0 || z < o) o = z;
            }
    }
    return z0;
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

} // namespace

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: avb-mkscene PHOTO.png OUTDIR [--frames N] [--grid 4]\n");
        return 2;
    }
    int frames = 30, grid = 1;
    std::string models = "build/models", meshdir = "build/mesh";
    for (int a = 3; a + 1 < argc; a += 2) {
        if (!strcmp(argv[a], "--frames")) frames = atoi(argv[a + 1]);
        else if (!strcmp(argv[a], "--grid")) grid = atoi(argv[a + 1]);
        else if (!strcmp(argv[a], "--models")) models = argv[a + 1];
        else if (!strcmp(argv[a], "--mesh")) meshdir = argv[a + 1];
        else { fprintf(stderr, "avb-mkscene: unknown option %s\n", argv[a]); return 2; }
    }
    if (frames < 1 || frames > 1000) { fprintf(stderr, "avb-mkscene: --frames must be 1..1000\n"); return 2; }
    if (grid != 1 && grid != 4) { fprintf(stderr, "avb-mkscene: --grid must be 1 or 4\n"); return 2; }
    std::string out = argv[2];
    cv::Mat photo = cv::imread(argv[1], cv::IMREAD_COLOR);
    if (photo.empty()) { fprintf(stderr, "avb-mkscene: %s: cannot decode the image\n", argv[1]); return 1; }
    // Scale the photograph to the frame height; it moves horizontally over a plain backdrop.
    const int cell_w = grid == 4 ? W / 2 : W, cell_h = grid == 4 ? H / 2 : H;
    // In a grid each photograph is 88% of its cell high and sits at the cell's bottom, so the top
    // row's heads keep clear of the frame's top rows, where registration maps no depth.
    const int photo_h = grid == 4 ? cell_h * 88 / 100 : cell_h, top = cell_h - photo_h;
    cv::Mat scaled;
    double scale = (double)photo_h / photo.rows;
    cv::resize(photo, scaled, cv::Size((int)std::lround(photo.cols * scale), photo_h), 0, 0, cv::INTER_AREA);

    const char *cascade = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_alt2.xml";
    cv::CascadeClassifier cc;
    if (!cc.load(cascade)) { fprintf(stderr, "avb-mkscene: %s: cannot load (package opencv-data)\n", cascade); return 1; }
    cv::Mat grey;
    cv::cvtColor(scaled, grey, cv::COLOR_BGR2GRAY);
    std::vector<cv::Rect> faces;
    cc.detectMultiScale(grey, faces, 1.1, 3, 0, cv::Size(photo_h / 8, photo_h / 8));
    if (faces.empty()) { fprintf(stderr, "avb-mkscene: %s: no face found in the photograph\n", argv[1]); return 1; }
    cv::Rect face = faces[0];
    for (const cv::Rect &r : faces) if (r.area() > face.area()) face = r;

    // The face surface: our own landmark model on the photograph, the canonical mesh fitted to it.
    mesh m;
    if (load_mesh(meshdir + "/face468.obj", meshdir + "/vtx68.txt", m)) return 1;
    size_t lm_bytes = 0;
    std::string lm_path = models + "/lm68.bin", det_path = models + "/face_cascade.bin";
    if (lm_model_arena_bytes(lm_path.c_str(), &lm_bytes)) return 1;
    std::vector<uint8_t> arena_mem(lm_bytes + (4u << 20));
    struct avb_arena arena;
    avb_arena_init(&arena, "mkscene", arena_mem.data(), arena_mem.size());
    struct lm_model *lm;
    struct avb_det_model *dm;
    if (lm_model_load(lm_path.c_str(), &arena, &lm) || avb_det_model_load_file(&dm, det_path.c_str(), &arena)) return 1;
    struct avb_det_box haar = { face.x, face.y, face.width, face.height, 0, 0 }, db;
    avb_det_box_to_dlib(dm, &haar, &db);
    struct lm_box box = { db.x, db.y, db.x + db.w - 1, db.y + db.h - 1 };
    std::vector<uint8_t> avg((size_t)scaled.cols * scaled.rows);
    for (int y = 0; y < scaled.rows; y++)
        for (int x = 0; x < scaled.cols; x++) {
            const cv::Vec3b &px = scaled.at<cv::Vec3b>(y, x);
            avg[(size_t)y * scaled.cols + x] = (uint8_t)((px[0] + px[1] + px[2]) / 3);   // dlib's grey
        }
    struct lm_shape shape;
    if (lm_fit_fixed(lm, avg.data(), scaled.cols, scaled.rows, scaled.cols, &box, &shape)) return 1;
    std::vector<float> face_map;
    const double z_head = render_face(m, shape, scaled.cols, scaled.rows, face_map);

    struct kin_calib calib; // the calibration every synthesised capture carries, in the driver's form
    const struct cap_kinect_calib *sc = &cap_kinect_1414_calib;
    kin_calib_from_values(&calib, sc->zero_plane, sc->reg, sc->pad, sc->const_shift);
    static uint16_t mm_of_raw[2048];
    static int32_t shift_q8[KIN_MM_MAX];
    std::vector<int32_t> x_q8(W * H);
    std::vector<int16_t> y_row(W * H);
    if (kin_reg_mm_table(&calib, mm_of_raw) || kin_reg_shift_table(&calib, shift_q8)) {
        fprintf(stderr, "avb-mkscene: the synthesiser's calibration is not valid\n");
        return 1;
    }
    kin_reg_pixel_table(&calib.reg, x_q8.data(), y_row.data());
    // mm -> the raw value whose mm is closest (the raw->mm table is monotonic over valid raws)
    static uint16_t raw_of_mm[KIN_MM_MAX];
    {
        int raw = 0;
        for (int mm = 0; mm < KIN_MM_MAX; mm++) {
            while (raw < 2046 && (mm_of_raw[raw] == 0 || mm_of_raw[raw] < mm)) raw++;
            int best = raw;
            if (raw > 0 && mm_of_raw[raw - 1] && std::abs(mm_of_raw[raw - 1] - mm) < std::abs(mm_of_raw[raw] - mm)) best = raw - 1;
            raw_of_mm[mm] = (uint16_t)best;
        }
    }

    FILE *idx = fopen((out + "/INDEX.txt").c_str(), "w");
    FILE *truth = fopen((out + "/scene.txt").c_str(), "w");
    if (!idx || !truth) { fprintf(stderr, "avb-mkscene: %s: cannot write (does the directory exist?)\n", out.c_str()); return 1; }
    fprintf(truth, "# frame face_x face_y face_w face_h head_mm (detector box in RGB pixels of the 640x480 frame; depth of the 68 landmarks' centroid; one line per person)\n");
    std::vector<uint16_t> depth(W * H);
    unsigned seed = 12345;
    for (int f = 0; f < frames; f++) {
        cv::Mat frame(H, W, CV_8UC3, cv::Scalar(92, 84, 78));          // plain grey-blue backdrop
        std::vector<scene_params> people;
        // One person per cell, each swaying side to side on its own phase (40 px at full frame).
        for (int c = 0; c < grid; c++) {
            int cx0 = (c % 2) * cell_w * (grid == 4), cy0 = (c / 2) * cell_h * (grid == 4);
            double phase = 2.0 * M_PI * (f / (double)frames + c / 4.0);
            int off = cx0 + (cell_w - scaled.cols) / 2 + (int)std::lround(40.0 * cell_h / H * std::sin(phase));
            cv::Rect cell(cx0, cy0, cell_w, cell_h), dst(off, cy0 + top, scaled.cols, photo_h), clip = dst & cell;
            scaled(cv::Rect(clip.x - off, 0, clip.width, photo_h)).copyTo(frame(clip));
            people.push_back({ face.x + off + face.width / 2.0, cy0 + top + face.y + face.height / 2.0,
                               (double)face.width, (double)face.height, z_head, (double)(cy0 + cell_h),
                               &face_map, off, cy0 + top, scaled.cols, photo_h });
            fprintf(truth, "%d %d %d %d %d %.0f\n", f, face.x + off, cy0 + top + face.y, face.width, face.height, z_head);
        }
        // Depth pixel (x, y) sees the scene point that registration sends to RGB pixel
        // ((x_q8 + shift(mm)) / 256, y): iterate on mm, since the shift depends on it.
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
        char name[64];
        snprintf(name, sizeof name, "r-%03d.ppm", f);
        if (write_ppm(out + "/" + name, frame)) return 1;
        fprintf(idx, "%s\n", name);
        snprintf(name, sizeof name, "d-%03d.pgm", f);
        if (write_pgm16(out + "/" + name, depth)) return 1;
        fprintf(idx, "%s\n", name);
    }
    fclose(idx);
    fclose(truth);
    fprintf(stderr, "avb-mkscene: %d frames, %d person(s), face %dx%d px at %.0f mm -> %s\n", frames, grid, face.width, face.height, z_head, out.c_str());
    return 0;
}
