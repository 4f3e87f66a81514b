/* SPDX-License-Identifier: Apache-2.0 */
/* test_scene.c — avb-mkscene --script: the commanded expressions show in the ground truth, the
 * warped photograph and the depth, and our landmark model follows them.
 * A 6-frame script at 10 fps on the default photograph: frame 1 neutral, 2 jaw drop (AU26 = 1),
 * 3 smile (AU12 = 1), 4 head turn (yaw 30), 5 nod (pitch 20), 6 neutral again; and an LFPW photograph with its
 * human .pts points (skipped without ../shared/data). */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>
#include "../support/test.h"
#include "blend/blend_basis.h"
#include "core/arena.h"

#ifndef SCENE_BUILD_DIR
#define SCENE_BUILD_DIR "build"
#endif
#define B SCENE_BUILD_DIR

static char tmp[256];
static int scene_ok;
static double gt[6][200];         /* truth rows */
static int gt_cols, gt_rows, col_x0, col_y0;

static const char script[] =
    "# test scene: one expression per frame\n"
    "fps 10\nduration 0.6\n"
    "key 0.1 AU26=0\nkey 0.1 AU26=1\nkey 0.2 AU26=1\nkey 0.2 AU26=0\n"
    "key 0.2 AU12=0\nkey 0.2 AU12=1\nkey 0.3 AU12=1\nkey 0.3 AU12=0\n"
    "key 0.3 yaw=0\nkey 0.3 yaw=30\nkey 0.4 yaw=30\nkey 0.4 yaw=0\n"
    "key 0.4 pitch=0\nkey 0.4 pitch=20\nkey 0.5 pitch=20\nkey 0.5 pitch=0\n";

static int write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    fputs(text, f);
    return fclose(f);
}

static int read_truth(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    char line[16384];
    gt_rows = 0;
    if (!fgets(line, sizeof line, f)) { fclose(f); return -1; }
    gt_cols = 0;
    col_x0 = col_y0 = -1;
    for (char *sv, *t = strtok_r(line, ",\n", &sv); t; t = strtok_r(NULL, ",\n", &sv), gt_cols++) {
        if (!strcmp(t, "x_0")) col_x0 = gt_cols;
        if (!strcmp(t, "y_0")) col_y0 = gt_cols;
    }
    while (gt_rows < 6 && fgets(line, sizeof line, f)) {
        int c = 0;
        for (char *sv, *t = strtok_r(line, ",\n", &sv); t && c < 200; t = strtok_r(NULL, ",\n", &sv)) gt[gt_rows][c++] = atof(t);
        gt_rows++;
    }
    fclose(f);
    return 0;
}

static double gx(int row, int k) { return gt[row][col_x0 + k]; }
static double gy(int row, int k) { return gt[row][col_y0 + k]; }

/* The first face's 68 points of `avatarbox faces IMAGE`. Returns 0 or -1. */
static int faces_points(const char *image, double *x, double *y)
{
    char cmd[512];
    snprintf(cmd, sizeof cmd, "%s/avatarbox faces %s 2>/dev/null", B, image);
    FILE *p = popen(cmd, "r");
    if (!p) return -1;
    static char buf[65536];
    size_t n = fread(buf, 1, sizeof buf - 1, p);
    buf[n] = 0;
    pclose(p);
    char *s = strstr(buf, "\"points\":[");
    if (!s) return -1;
    s += strlen("\"points\":[");
    for (int k = 0; k < 68; k++) {
        while (*s == '[' || *s == ',' || *s == ' ') s++;
        char *e;
        x[k] = strtod(s, &e);
        if (e == s || *e != ',') return -1;
        y[k] = strtod(e + 1, &s);
        if (*s != ']') return -1;
        s++;
    }
    return 0;
}

static int read_ppm(const char *path, uint8_t *rgb)
{
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    int w, h, m;
    int ok = fscanf(f, "P6 %d %d %d", &w, &h, &m) == 3 && w == 640 && h == 480 && fgetc(f) != EOF &&
             fread(rgb, 1, 640 * 480 * 3, f) == 640 * 480 * 3;
    fclose(f);
    return ok ? 0 : -1;
}

static int read_pgm16(const char *path, uint16_t *d)
{
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    int w, h, m;
    int ok = fscanf(f, "P5 %d %d %d", &w, &h, &m) == 3 && w == 640 && h == 480 && fgetc(f) != EOF &&
             fread(d, 2, 640 * 480, f) == 640 * 480;
    fclose(f);
    return ok ? 0 : -1;
}

static double fit_value(const char *dir, const char *key)
{
    char path[512], k[64];
    double v;
    snprintf(path, sizeof path, "%s/fit.txt", dir);
    FILE *f = fopen(path, "r");
    if (!f) return NAN;
    while (fscanf(f, "%63s %lf", k, &v) == 2)
        if (!strcmp(k, key)) { fclose(f); return v; }
    fclose(f);
    return NAN;
}

static double iod(int row) { return hypot(gx(row, 45) - gx(row, 36), gy(row, 45) - gy(row, 36)); }

TEST(scene_generates_truth)
{
    char path[512], cmd[2048];
    snprintf(tmp, sizeof tmp, "/tmp/avb-scene.XXXXXX");
    CHECK(mkdtemp(tmp) != NULL);
    snprintf(path, sizeof path, "%s/t.script", tmp);
    CHECK(write_text(path, script) == 0);
    snprintf(cmd, sizeof cmd, "%s/avb-mkscene %s/default-scene/astronaut.png %s --script %s 2>%s/mk.log", B, B, tmp, path, tmp);
    int rc = system(cmd);
    CHECK_EQ_INT(rc, 0);
    snprintf(path, sizeof path, "%s/truth.csv", tmp);
    CHECK(read_truth(path) == 0);
    CHECK_EQ_INT(gt_rows, 6);
    CHECK(col_x0 == 7 && col_y0 == 7 + 68);            /* frame, timestamp_s, AU26, AU12, yaw, pitch, roll, x_0.. */
    CHECK_EQ_INT(gt_cols, 7 + 136);
    /* frame, t, AU26, AU12 then yaw */
    CHECK_NEAR(gt[1][2], 1.0, 1e-9); CHECK_NEAR(gt[1][3], 0.0, 1e-9);
    CHECK_NEAR(gt[2][2], 0.0, 1e-9); CHECK_NEAR(gt[2][3], 1.0, 1e-9);
    CHECK_NEAR(gt[3][4], 30.0, 1e-9); CHECK_NEAR(gt[4][4], 0.0, 1e-9); CHECK_NEAR(gt[4][5], 20.0, 1e-9);
    CHECK_NEAR(gt[5][5], 0.0, 1e-9);
    scene_ok = rc == 0 && gt_rows == 6 && col_x0 > 0;
}

TEST(neutral_truth_matches_the_photographs_landmarks)
{
    if (!scene_ok) SKIP("no scene");
    char img[512];
    double x[68], y[68], sum = 0, worst = 0;
    snprintf(img, sizeof img, "%s/r-000.ppm", tmp);
    CHECK(faces_points(img, x, y) == 0);
    for (int k = 0; k < 68; k++) {
        double e = hypot(x[k] - gx(0, k), y[k] - gy(0, k));
        sum += e;
        if (e > worst) worst = e;
    }
    NOTE("neutral frame: our landmark model vs the ground truth: mean %.3f px, worst %.3f px", sum / 68, worst);
    CHECK(sum / 68 < 1.0);
    CHECK(worst < 2.0);
    /* the last frame is neutral again: the same points */
    for (int k = 0; k < 68; k++) { CHECK_NEAR(gx(5, k), gx(0, k), 1e-6); CHECK_NEAR(gy(5, k), gy(0, k), 1e-6); }
}

TEST(jaw_drop_moves_chin_mouth_pixels_and_depth)
{
    if (!scene_ok) SKIP("no scene");
    /* expected chin drop: the basis' AU26 delta of landmark 8 relative to the nose (33), mm -> px */
    static uint8_t mem[1 << 20];
    struct avb_arena a;
    avb_arena_init(&a, "test", mem, sizeof mem);
    struct blend_basis b;
    int loaded = blend_basis_load(&a, B "/basis/face.avbs", &b) == 0;
    CHECK(loaded);
    if (!loaded) return;
    int t = blend_basis_find(&b, "AU26");
    CHECK(t >= 0);
    if (t < 0) return;
    const int16_t *dv = b.dv_mm_q10 + (long)t * b.n_vertices * 3;
    double drop_mm = -(dv[3 * b.landmarks[8] + 1] - dv[3 * b.landmarks[33] + 1]) / 1024.0;
    double s = fit_value(tmp, "s_px_per_mm"), phi = fit_value(tmp, "phi_deg") * M_PI / 180;
    double want = drop_mm * s * cos(phi);
    double d0 = gy(0, 8) - gy(0, 33), d1 = gy(1, 8) - gy(1, 33);
    NOTE("AU26 = 1: chin 8 below nose 33 grows %.2f px (basis: %.2f mm x %.3f px/mm = %.2f px); inner lips 62-66 %.2f -> %.2f px",
         d1 - d0, drop_mm, s, want, hypot(gx(0, 62) - gx(0, 66), gy(0, 62) - gy(0, 66)), hypot(gx(1, 62) - gx(1, 66), gy(1, 62) - gy(1, 66)));
    CHECK(drop_mm > 8);
    CHECK(fabs((d1 - d0) - want) < 0.1 * want);
    CHECK(hypot(gx(1, 62) - gx(1, 66), gy(1, 62) - gy(1, 66)) > hypot(gx(0, 62) - gx(0, 66), gy(0, 62) - gy(0, 66)) + 3.0);
    /* the warped image: changed around the mouth, unchanged far from the face */
    static uint8_t im0[640 * 480 * 3], im1[640 * 480 * 3], im4[640 * 480 * 3];
    char p[512];
    snprintf(p, sizeof p, "%s/r-000.ppm", tmp); CHECK(read_ppm(p, im0) == 0);
    snprintf(p, sizeof p, "%s/r-001.ppm", tmp); CHECK(read_ppm(p, im1) == 0);
    snprintf(p, sizeof p, "%s/r-005.ppm", tmp); CHECK(read_ppm(p, im4) == 0);
    double mx0 = 1e9, mx1 = -1e9, my0 = 1e9, my1 = -1e9, fx0 = 1e9, fx1 = -1e9, fy0 = 1e9, fy1 = -1e9;
    for (int k = 48; k < 68; k++) { mx0 = fmin(mx0, gx(0, k)); mx1 = fmax(mx1, gx(0, k)); my0 = fmin(my0, gy(0, k)); my1 = fmax(my1, gy(0, k)); }
    for (int k = 0; k < 68; k++) { fx0 = fmin(fx0, gx(0, k)); fx1 = fmax(fx1, gx(0, k)); fy0 = fmin(fy0, gy(0, k)); fy1 = fmax(fy1, gy(0, k)); }
    double fw = fx1 - fx0, mouth = 0, far = 0, neutral = 0;
    int nm = 0, nf = 0;
    for (int y = 0; y < 480; y++)
        for (int x = 0; x < 640; x++) {
            double d = 0, dn = 0;
            for (int c = 0; c < 3; c++) { d += abs(im1[3 * (y * 640 + x) + c] - im0[3 * (y * 640 + x) + c]); dn += abs(im4[3 * (y * 640 + x) + c] - im0[3 * (y * 640 + x) + c]); }
            neutral += dn;
            if (x >= mx0 && x <= mx1 && y >= my0 && y <= my1 + 10) { mouth += d / 3; nm++; }
            if (x < fx0 - fw || x > fx1 + fw || y < fy0 - fw || y > fy1 + fw) { far += d; nf++; }
        }
    NOTE("AU26 frame vs neutral: mean |difference| %.1f grey levels in the mouth box (%d px), %.0f summed over %d px beyond a face width",
         mouth / nm, nm, far, nf);
    CHECK(nm > 50 && mouth / nm > 8.0);
    CHECK(nf > 10000 && far == 0);
    CHECK(neutral == 0);                          /* neutral again = the same image */
    /* depth: the face surface changes (raw differences beyond the +-1 sensor noise), not elsewhere */
    static uint16_t d0r[640 * 480], d1r[640 * 480], d4r[640 * 480];
    snprintf(p, sizeof p, "%s/d-000.pgm", tmp); CHECK(read_pgm16(p, d0r) == 0);
    snprintf(p, sizeof p, "%s/d-001.pgm", tmp); CHECK(read_pgm16(p, d1r) == 0);
    snprintf(p, sizeof p, "%s/d-005.pgm", tmp); CHECK(read_pgm16(p, d4r) == 0);
    int changed = 0, changed_neutral = 0;
    double cy = 0;
    for (int i = 0; i < 640 * 480; i++) {
        if (abs(d1r[i] - d0r[i]) > 3) { changed++; cy += i / 640; }
        if (abs(d4r[i] - d0r[i]) > 3) changed_neutral++;
    }
    NOTE("depth: %d pixels change by more than 3 raw with AU26 (mean row %.0f; mouth rows %.0f..%.0f in RGB), %d when neutral again",
         changed, changed ? cy / changed : 0, my0, my1, changed_neutral);
    CHECK(changed > 30);
    CHECK(changed && cy / changed > fy0 + 0.5 * (fy1 - fy0) - 20);   /* the lower face (depth rows are close to RGB rows) */
    CHECK_EQ_INT(changed_neutral, 0);
}

TEST(landmark_model_follows_the_smile)
{
    if (!scene_ok) SKIP("no scene");
    char img[512];
    double x0[68], y0[68], x[68], y[68], sum = 0, corner = 0, moved = 0, follow = 0;
    snprintf(img, sizeof img, "%s/r-000.ppm", tmp);
    CHECK(faces_points(img, x0, y0) == 0);
    snprintf(img, sizeof img, "%s/r-002.ppm", tmp);
    CHECK(faces_points(img, x, y) == 0);
    for (int k = 0; k < 68; k++) sum += hypot(x[k] - gx(2, k), y[k] - gy(2, k));
    for (int k = 48; k <= 54; k += 6) {
        double tx = gx(2, k) - gx(0, k), ty = gy(2, k) - gy(0, k);      /* the truth's corner motion */
        corner += hypot(x[k] - gx(2, k), y[k] - gy(2, k)) / 2;
        moved += hypot(tx, ty) / 2;
        follow += ((x[k] - x0[k]) * tx + (y[k] - y0[k]) * ty) / (tx * tx + ty * ty) / 2;   /* model motion along it */
    }
    double io = iod(2);
    NOTE("AU12 = 1: corners 48/54 move %.2f px in the truth; our model moves them %.0f%% of that way; model vs truth: "
         "mean %.2f px over 68 points (%.1f%% of the %.1f px outer-eye distance), corners %.2f px", moved, 100 * follow, sum / 68,
         100 * sum / 68 / io, io, corner);
    CHECK(moved > 2.0);
    CHECK(sum / 68 < 0.03 * io);
    CHECK(follow > 0.3);
}

TEST(head_turn_moves_the_face)
{
    if (!scene_ok) SKIP("no scene");
    char img[512];
    double x[68], y[68], sum = 0;
    snprintf(img, sizeof img, "%s/r-003.ppm", tmp);
    double nose = gx(3, 30) - gx(0, 30), contour = (gx(3, 16) - gx(3, 0)) / (gx(0, 16) - gx(0, 0));
    CHECK(faces_points(img, x, y) == 0);
    for (int k = 17; k < 68; k++) sum += hypot(x[k] - gx(3, k), y[k] - gy(3, k));
    NOTE("yaw 30: nose tip moves %.1f px (image left), face width x%.2f; our model vs truth on points 17..67: mean %.2f px (%.1f%% of the outer-eye distance)",
         nose, contour, sum / 51, 100 * sum / 51 / iod(0));
    CHECK(nose < -10);
    CHECK(contour < 0.97);
    CHECK(sum / 51 < 0.08 * iod(0));
    /* pitch 20: the nose tip goes down, towards the mouth; the face gets shorter */
    snprintf(img, sizeof img, "%s/r-004.ppm", tmp);
    double down = gy(4, 30) - gy(0, 30), nose_mouth = (gy(4, 51) - gy(4, 30)) / (gy(0, 51) - gy(0, 30));
    double height = (gy(4, 8) - gy(4, 27)) / (gy(0, 8) - gy(0, 27));
    CHECK(faces_points(img, x, y) == 0);
    sum = 0;
    for (int k = 17; k < 68; k++) sum += hypot(x[k] - gx(4, k), y[k] - gy(4, k));
    NOTE("pitch 20: nose tip moves %+.1f px, nose-to-lip x%.2f, brow-to-chin x%.2f; our model vs truth on 17..67: mean %.2f px (%.1f%%)",
         down, nose_mouth, height, sum / 51, 100 * sum / 51 / iod(0));
    CHECK(nose_mouth < 0.8);
    CHECK(height < 0.97);
    CHECK(sum / 51 < 0.08 * iod(0));
}

TEST(bad_script_names_file_and_line)
{
    char path[512], cmd[2048], log[512];
    snprintf(path, sizeof path, "%s/bad.script", tmp);
    CHECK(write_text(path, "fps 30\nkey 1.0 AU12=1\nkey 2.0 AU77=1\n") == 0);
    snprintf(log, sizeof log, "%s/bad.log", tmp);
    snprintf(cmd, sizeof cmd, "%s/avb-mkscene %s/default-scene/astronaut.png %s --script %s 2>%s", B, B, tmp, path, log);
    CHECK(system(cmd) != 0);
    FILE *f = fopen(log, "r");
    char buf[4096] = "";
    if (f) { size_t n = fread(buf, 1, sizeof buf - 1, f); buf[n] = 0; fclose(f); }
    CHECK(strstr(buf, "bad.script:3: unknown target 'AU77'") != NULL);
}

TEST(lfpw_identity_with_human_points)
{
    const char *data = test_shared_data();
    if (!data) SKIP("../shared/data not found (shared test data absent)");
    static char photo[4200], pts[4200], dir[512], cmd[16384], path[4200];
    snprintf(photo, sizeof photo, "%s/faces/lfpw-train/image_0002.png", data);
    snprintf(pts, sizeof pts, "%s/faces/lfpw-train/image_0002.pts", data);
    if (access(photo, R_OK) || access(pts, R_OK)) SKIP("lfpw-train/image_0002 not found");
    snprintf(dir, sizeof dir, "%s/lfpw", tmp);
    CHECK(mkdir(dir, 0755) == 0);
    snprintf(path, sizeof path, "%s/t.script", tmp);
    snprintf(cmd, sizeof cmd, "%s/avb-mkscene %s %s --pts %s --face-mm 900 --script %s 2>%s/mk.log", B, photo, dir, pts, path, dir);
    CHECK_EQ_INT(system(cmd), 0);
    snprintf(path, sizeof path, "%s/truth.csv", dir);
    CHECK(read_truth(path) == 0);
    CHECK_EQ_INT(gt_rows, 6);
    if (gt_rows != 6) return;
    /* the neutral truth is the human points, scaled and placed as fit.txt says */
    double sc = fit_value(dir, "photo_scale"), ox = fit_value(dir, "ox"), oy = fit_value(dir, "oy"), worst = 0;
    FILE *f = fopen(pts, "r");
    char line[256];
    int k = -1;
    while (f && fgets(line, sizeof line, f)) {
        double a, b;
        if (strchr(line, '{')) { k = 0; continue; }
        if (k < 0 || k >= 68 || sscanf(line, "%lf %lf", &a, &b) != 2) continue;
        double ex = (a - 1 + 0.5) * sc - 0.5 + ox, ey = (b - 1 + 0.5) * sc - 0.5 + oy;
        worst = fmax(worst, hypot(ex - gx(0, k), ey - gy(0, k)));
        k++;
    }
    if (f) fclose(f);
    CHECK_EQ_INT(k, 68);
    double z0 = fit_value(dir, "z0_mm");
    NOTE("image_0002: head at %.0f mm (asked 900), neutral truth within %.4f px of the human points", z0, worst);
    CHECK(fabs(z0 - 900) < 5);
    CHECK(worst < 0.01);
    /* our model on the neutral and the smile frame, against the truth */
    double x[68], y[68], e0 = 0, e2 = 0;
    snprintf(path, sizeof path, "%s/r-000.ppm", dir);
    CHECK(faces_points(path, x, y) == 0);
    for (int i = 0; i < 68; i++) e0 += hypot(x[i] - gx(0, i), y[i] - gy(0, i)) / 68;
    snprintf(path, sizeof path, "%s/r-002.ppm", dir);
    CHECK(faces_points(path, x, y) == 0);
    for (int i = 0; i < 68; i++) e2 += hypot(x[i] - gx(2, i), y[i] - gy(2, i)) / 68;
    NOTE("image_0002: our model vs truth: neutral %.2f px (%.1f%%), smile %.2f px (%.1f%% of the %.1f px outer-eye distance)",
         e0, 100 * e0 / iod(0), e2, 100 * e2 / iod(2), iod(2));
    CHECK(e0 < 0.05 * iod(0));
    CHECK(e2 < 0.05 * iod(2));
}

int main(void)
{
    RUN(scene_generates_truth);
    RUN(neutral_truth_matches_the_photographs_landmarks);
    RUN(jaw_drop_moves_chin_mouth_pixels_and_depth);
    RUN(landmark_model_follows_the_smile);
    RUN(head_turn_moves_the_face);
    RUN(bad_script_names_file_and_line);
    RUN(lfpw_identity_with_human_points);
    if (tmp[0] && !getenv("AVB_KEEP_TMP")) {
        char cmd[600];
        snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
        if (system(cmd)) {}
    }
    return test_summary();
}
