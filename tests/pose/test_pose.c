/* SPDX-License-Identifier: Apache-2.0 */
/* test_pose.c — src/pose against known poses (synthetic captures of the canonical mesh), against
 * its double reference (tests/pose/ref_pose.c), the fixed-point pieces on their own, and the
 * no-allocation contract. */
#include <errno.h>
#include <string.h>
#include "../support/alloc_count.h"
#include "../support/test.h"
#include "pose/pose.h"
#include "pose/pose_la.h"
#include "ref_pose.h"
#include "synth.h"

#ifndef POSE_BUILD_DIR
#define POSE_BUILD_DIR "build"
#endif
#define DEG (M_PI / 180)

static struct syn_mesh mesh;
static uint16_t depth[SYN_W * SYN_H];
static double cam[4];
static struct pose_camera pcam;
static struct pose_params pp;

static void need_mesh(void)
{
    static int st;
    if (!st) st = syn_mesh_load(&mesh, POSE_BUILD_DIR) == 0 ? 1 : -1;
    if (st < 0) SKIP("build/mesh/face468.obj absent (made by the basis rule)");
}

static void r_to_q30(const double r[3][3], q30_t o[3][3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) o[i][j] = q30_from_double(r[i][j]);
}
static void q30_to_r(const q30_t o[3][3], double r[3][3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) r[i][j] = q30_to_double(o[i][j]);
}

struct scene {
    double yaw, pitch, roll, t[3], r[3][3];
    double px[POSE_POINTS][2];
    struct lm_px_q8 q8[POSE_POINTS];
};

static void make_scene(struct scene *s, double yaw, double pitch, double roll, double tx, double ty, double tz,
                       double noise_px, uint32_t *seed)
{
    s->yaw = yaw; s->pitch = pitch; s->roll = roll;
    s->t[0] = tx; s->t[1] = ty; s->t[2] = tz;
    ref_rot_from_euler(yaw, pitch, roll, s->r);
    syn_project(pose_canon68_mm, POSE_POINTS, s->r, s->t, cam, s->px, NULL);
    for (int i = 0; i < POSE_POINTS; i++) {
        for (int k = 0; k < 2; k++) s->px[i][k] += noise_px * syn_gauss(seed);
        s->q8[i].x = (int32_t)lround(s->px[i][0] * 256);
        s->q8[i].y = (int32_t)lround(s->px[i][1] * 256);
        s->px[i][0] = s->q8[i].x / 256.0; /* the reference sees exactly what the fixed path sees */
        s->px[i][1] = s->q8[i].y / 256.0;
    }
}

static void random_scene(struct scene *s, uint32_t *seed, double noise_px)
{
    double yaw = (syn_uniform(seed) * 2 - 1) * 40 * DEG, pitch = (syn_uniform(seed) * 2 - 1) * 25 * DEG;
    double roll = (syn_uniform(seed) * 2 - 1) * 20 * DEG, tz = 550 + syn_uniform(seed) * 650;
    double tx = (syn_uniform(seed) * 2 - 1) * 0.25 * tz, ty = (syn_uniform(seed) * 2 - 1) * 0.18 * tz;
    make_scene(s, yaw, pitch, roll, tx, ty, tz, noise_px, seed);
}

static double t_err(const mm_q4 t[3], const double ref[3])
{
    double e = 0;
    for (int k = 0; k < 3; k++) e += (t[k] / 16.0 - ref[k]) * (t[k] / 16.0 - ref[k]);
    return sqrt(e);
}

TEST(canon_table)
{
    double c[3] = { 0, 0, 0 };
    for (int i = 0; i < POSE_POINTS; i++)
        for (int k = 0; k < 3; k++) {
            c[k] += pose_canon68_mm[i][k] / POSE_POINTS;
            CHECK_NEAR(pose_canon68.pt_mm_q4[i][k] / 16.0, pose_canon68_mm[i][k], 1.0 / 32 + 1e-9);
        }
    for (int k = 0; k < 3; k++) CHECK_NEAR(c[k], 0, 1e-6);
    double iod = pose_canon68_mm[45][0] - pose_canon68_mm[36][0];
    NOTE("outer eye corners %.1f mm apart, nose tip z %.1f mm, chin y %.1f mm", iod, pose_canon68_mm[30][2], pose_canon68_mm[8][1]);
    CHECK(iod > 80 && iod < 100);                                      /* adult outer canthal distance */
    CHECK_NEAR(pose_canon68_mm[36][0], -pose_canon68_mm[45][0], 0.01); /* mirror symmetric */
    CHECK_NEAR(pose_canon68_mm[36][1], pose_canon68_mm[45][1], 0.01);
    CHECK(pose_canon68_mm[8][1] > 50);   /* chin below */
    for (int i = 0; i < POSE_POINTS; i++) CHECK(pose_canon68_mm[30][2] <= pose_canon68_mm[i][2]); /* nose nearest */
}

TEST(la_solve_random)
{
    uint32_t seed = 7;
    double worst = 0;
    for (int trial = 0; trial < 200; trial++) {
        int n = 3 + trial % 4;
        double m[6][6], a[36], b[6], x[6];
        int64_t ai[36], bi[6], xi[6];
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) m[i][j] = syn_gauss(&seed) * pow(10, (i % 3) - 1);
        double sc = pow(2, 20 + trial % 20);
        for (int i = 0; i < n; i++) {
            for (int j = 0; j < n; j++) {
                double s = i == j ? 0.1 : 0;
                for (int k = 0; k < n; k++) s += m[k][i] * m[k][j];
                a[i * n + j] = s;
            }
            b[i] = syn_gauss(&seed);
        }
        for (int i = 0; i < n * n; i++) { ai[i] = llround(a[i] * sc); a[i] = ai[i] / sc; }
        for (int i = 0; i < n; i++) { bi[i] = llround(b[i] * sc); b[i] = bi[i] / sc; }
        CHECK_EQ_INT(pla_solve(n, ai, bi, 24, xi), 0);
        /* double Gaussian elimination */
        double g[6][7];
        for (int i = 0; i < n; i++) { for (int j = 0; j < n; j++) g[i][j] = a[i * n + j]; g[i][n] = b[i]; }
        for (int c = 0; c < n; c++)
            for (int i = c + 1; i < n; i++) {
                double f = g[i][c] / g[c][c];
                for (int j = c; j <= n; j++) g[i][j] -= f * g[c][j];
            }
        for (int i = n - 1; i >= 0; i--) {
            double s = g[i][n];
            for (int j = i + 1; j < n; j++) s -= g[i][j] * x[j];
            x[i] = s / g[i][i];
        }
        double xn = 0, en = 0;
        for (int i = 0; i < n; i++) { xn += x[i] * x[i]; en += (xi[i] / 16777216.0 - x[i]) * (xi[i] / 16777216.0 - x[i]); }
        double rel = sqrt(en / xn);
        if (rel > worst) worst = rel;
    }
    NOTE("pla_solve worst relative error %.2g over 200 random SPD systems (n 3..6)", worst);
    CHECK(worst < 1e-2); /* conditioning up to ~1e6 by construction */
    int64_t z[4] = { 0 }, bb[2] = { 1, 1 }, xx[2];
    CHECK_EQ_INT(pla_solve(2, z, bb, 0, xx), -ERANGE); /* unconstrained unknown */
}

TEST(jacobi4_eigen)
{
    uint32_t seed = 3;
    double worst = 0;
    for (int trial = 0; trial < 100; trial++) {
        double a[4][4];
        int32_t ai[4][4];
        for (int i = 0; i < 4; i++)
            for (int j = i; j < 4; j++) a[i][j] = a[j][i] = (syn_uniform(&seed) * 2 - 1) * 0.25;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) { ai[i][j] = (int32_t)lround(a[i][j] * (1 << 28)); a[i][j] = ai[i][j] / 268435456.0; }
        q30_t v[4][4];
        pla_jacobi4(ai, v);
        /* A V = V D: every column of V is an eigenvector with eigenvalue ai[k][k]. */
        for (int k = 0; k < 4; k++)
            for (int i = 0; i < 4; i++) {
                double s = 0;
                for (int j = 0; j < 4; j++) s += a[i][j] * q30_to_double(v[j][k]);
                double e = fabs(s - q30_to_double(v[i][k]) * ai[k][k] / 268435456.0);
                if (e > worst) worst = e;
            }
        for (int i = 0; i < 4; i++) /* orthonormal */
            for (int j = 0; j < 4; j++) {
                double s = 0;
                for (int k = 0; k < 4; k++) s += q30_to_double(v[k][i]) * q30_to_double(v[k][j]);
                CHECK_NEAR(s, i == j, 1e-6);
            }
    }
    NOTE("jacobi4 worst |A v - lambda v| %.2g (entries up to 0.25)", worst);
    CHECK(worst < 2e-5);
}

TEST(euler_round_trip)
{
    uint32_t seed = 11;
    for (int trial = 0; trial < 200; trial++) {
        double y = (syn_uniform(&seed) * 2 - 1) * 80 * DEG, p = (syn_uniform(&seed) * 2 - 1) * 80 * DEG;
        double r = (syn_uniform(&seed) * 2 - 1) * 170 * DEG, m[3][3], y2, p2, r2;
        q30_t q[3][3];
        ref_rot_from_euler(y, p, r, m);
        ref_euler(m, &y2, &p2, &r2);
        CHECK_NEAR(y2, y, 1e-9);
        CHECK_NEAR(p2, p, 1e-9);
        CHECK_NEAR(r2, r, 1e-9);
        r_to_q30(m, q);
        q16_t a, b, c;
        pose_euler(q, &a, &b, &c);
        CHECK_NEAR(q16_to_double(a), y, 1e-4);
        CHECK_NEAR(q16_to_double(b), p, 1e-4);
        CHECK_NEAR(q16_to_double(c), r, 1e-4);
    }
    /* sign conventions of pose.h: positive yaw turns the nose (model -z) towards image left (-x) */
    double m[3][3];
    ref_rot_from_euler(0.3, 0, 0, m);
    CHECK(-m[0][2] < 0);
    ref_rot_from_euler(0, 0.3, 0, m); /* positive pitch: nose down (+y) */
    CHECK(-m[1][2] > 0);
}

TEST(kabsch_exact_and_weighted)
{
    uint32_t seed = 5;
    mm_q4 meas[POSE_POINTS][3];
    q15_t w[POSE_POINTS];
    double wd[POSE_POINTS], measd[POSE_POINTS][3];
    double worst_deg = 0, worst_mm = 0;
    for (int trial = 0; trial < 100; trial++) {
        struct scene s;
        random_scene(&s, &seed, 0);
        double xc[POSE_POINTS][3];
        syn_project(pose_canon68_mm, POSE_POINTS, s.r, s.t, cam, NULL, xc);
        for (int i = 0; i < POSE_POINTS; i++) {
            w[i] = (q15_t)(8192 + (int)(syn_uniform(&seed) * 24000));
            for (int k = 0; k < 3; k++) meas[i][k] = (mm_q4)lround(xc[i][k] * 16);
            if (trial & 1 && i % 5 == 0) { /* corrupted points with weight 0 must not matter */
                meas[i][0] += 16 * 200;
                w[i] = 0;
            }
            wd[i] = w[i] / 32768.0;
            for (int k = 0; k < 3; k++) measd[i][k] = meas[i][k] / 16.0;
        }
        q30_t r[3][3];
        mm_q4 t[3];
        int32_t rms;
        CHECK_EQ_INT(pose_kabsch(pose_canon68.pt_mm_q4, meas, w, POSE_POINTS, r, t, &rms), 0);
        double rd[3][3], rr[3][3], tr[3];
        q30_to_r(r, rd);
        double e = ref_rot_angle(rd, s.r) / DEG, te = t_err(t, s.t);
        if (e > worst_deg) worst_deg = e;
        if (te > worst_mm) worst_mm = te;
        CHECK(rms < 256 / 8); /* only the 1/16 mm rounding of the inputs */
        CHECK_EQ_INT(ref_kabsch(pose_canon68_mm, measd, wd, POSE_POINTS, rr, tr), 0);
        CHECK(ref_rot_angle(rd, rr) / DEG < 0.01);
        CHECK(t_err(t, tr) < 0.1);
    }
    NOTE("noise-free Kabsch (inputs rounded to 1/16 mm): worst %.4f deg, %.3f mm", worst_deg, worst_mm);
    CHECK(worst_deg < 0.02);
    CHECK(worst_mm < 0.1);
    for (int i = 0; i < POSE_POINTS; i++) w[i] = i < 2 ? Q15_MAX : 0;
    q30_t r[3][3];
    mm_q4 t[3];
    CHECK_EQ_INT(pose_kabsch(pose_canon68.pt_mm_q4, meas, w, POSE_POINTS, r, t, NULL), -ERANGE);
}

/* One synthetic capture through pose_estimate and ref_estimate; returns errors against the truth. */
static void run_capture(const struct scene *s, int with_depth, struct pose_result *res, struct ref_pose *ref,
                        double *deg, double *mm)
{
    struct avb_depth d = { depth, SYN_W, SYN_H, SYN_W };
    const struct avb_depth *dp = with_depth ? &d : NULL;
    CHECK_EQ_INT(pose_estimate(&pose_canon68, &pp, &pcam, s->q8, dp, res), 0);
    CHECK_EQ_INT(ref_estimate(pose_canon68_mm, &pp, cam, s->px, dp, ref), 0);
    double rd[3][3];
    q30_to_r(res->r_q30, rd);
    *deg = ref_rot_angle(rd, s->r) / DEG;
    *mm = t_err(res->t_mm_q4, s->t);
}

static void synthetic_set(int with_depth, double lim_deg, double lim_mm, double lim_agree_deg, double lim_agree_mm)
{
    need_mesh();
    uint32_t seed = with_depth ? 101 : 202;
    double sum_deg = 0, max_deg = 0, sum_mm = 0, max_mm = 0, max_angle_err = 0, agree_deg = 0, agree_mm = 0;
    int n = 40;
    for (int trial = 0; trial < n; trial++) {
        struct scene s;
        random_scene(&s, &seed, 0.5);
        syn_render(depth, &mesh, s.r, s.t, cam, 2500, 1.5, 0.02, &seed);
        struct pose_result res;
        struct ref_pose ref;
        double deg, mm;
        run_capture(&s, with_depth, &res, &ref, &deg, &mm);
        CHECK_EQ_INT(res.method, with_depth ? POSE_KABSCH : POSE_PNP);
        CHECK_EQ_INT(ref.method, res.method);
        sum_deg += deg; sum_mm += mm;
        if (deg > max_deg) max_deg = deg;
        if (mm > max_mm) max_mm = mm;
        double ea[3] = { q16_to_double(res.yaw_q16) - s.yaw, q16_to_double(res.pitch_q16) - s.pitch,
                         q16_to_double(res.roll_q16) - s.roll };
        for (int k = 0; k < 3; k++)
            if (fabs(ea[k]) / DEG > max_angle_err) max_angle_err = fabs(ea[k]) / DEG;
        double rd[3][3];
        q30_to_r(res.r_q30, rd);
        double ad = ref_rot_angle(rd, ref.r) / DEG, am = t_err(res.t_mm_q4, ref.t);
        if (ad > agree_deg) agree_deg = ad;
        if (am > agree_mm) agree_mm = am;
    }
    NOTE("%s: rotation error mean %.2f max %.2f deg (worst single angle %.2f deg), translation mean %.2f max %.2f mm;"
         " fixed vs double max %.4f deg %.3f mm", with_depth ? "Kabsch (depth)" : "PnP (no depth)", sum_deg / n, max_deg,
         max_angle_err, sum_mm / n, max_mm, agree_deg, agree_mm);
    CHECK(max_angle_err < lim_deg);
    CHECK(max_mm < lim_mm);
    CHECK(agree_deg < lim_agree_deg);
    CHECK(agree_mm < lim_agree_mm);
}

TEST(pose_depth_synthetic) { synthetic_set(1, 2.0, 5.0, 0.05, 0.5); }
TEST(pose_depth_pure_kabsch)
{
    pp.refine_iters = 0; /* the paper's rigid alignment alone, no reprojection refinement */
    synthetic_set(1, 2.5, 5.0, 0.05, 0.5);
    pose_params_default(&pp);
}
TEST(pose_pnp_synthetic) { synthetic_set(0, 4.0, 15.0, 0.05, 1.0); }

TEST(pose_occluder_flagged)
{
    need_mesh();
    uint32_t seed = 77;
    int trials = 20, missed = 0, false_flags = 0;
    double max_deg = 0;
    for (int trial = 0; trial < trials; trial++) {
        struct scene s;
        random_scene(&s, &seed, 0.5);
        syn_render(depth, &mesh, s.r, s.t, cam, 2500, 1.5, 0.02, &seed);
        /* a hand 150 mm in front of the face over the mouth (points 48..67) */
        int x0 = 10000, y0 = 10000, x1 = -1, y1 = -1;
        for (int i = 48; i < 68; i++) {
            if (s.px[i][0] < x0) x0 = (int)s.px[i][0];
            if (s.px[i][0] > x1) x1 = (int)s.px[i][0];
            if (s.px[i][1] < y0) y0 = (int)s.px[i][1];
            if (s.px[i][1] > y1) y1 = (int)s.px[i][1];
        }
        syn_occlude(depth, x0 - 6, y0 - 6, x1 + 7, y1 + 7, (uint16_t)(s.t[2] - 150));
        struct pose_result res;
        struct ref_pose ref;
        double deg, mm;
        run_capture(&s, 1, &res, &ref, &deg, &mm);
        CHECK_EQ_INT(res.method, POSE_KABSCH);
        for (int i = 48; i < 68; i++) missed += !(res.flags[i] & POSE_PT_OCCLUDED);
        for (int i = 17; i < 48; i++) { /* points whose depth window does not touch the hand */
            int r = pp.depth_radius, u = (int)lround(s.px[i][0]), v = (int)lround(s.px[i][1]);
            if (u + r < x0 - 6 || u - r >= x1 + 7 || v + r < y0 - 6 || v - r >= y1 + 7)
                false_flags += (res.flags[i] & POSE_PT_OCCLUDED) != 0;
        }
        for (int i = 0; i < POSE_POINTS; i++) CHECK_EQ_INT(res.flags[i] & POSE_PT_OCCLUDED, ref.flags[i] & POSE_PT_OCCLUDED);
        if (deg > max_deg) max_deg = deg;
        CHECK(mm < 6);
    }
    NOTE("occluder over the mouth: %d of %d mouth points not flagged, %d brow/nose/eye points flagged, max %.2f deg",
         missed, trials * 20, false_flags, max_deg);
    CHECK_EQ_INT(missed, 0);
    /* occlusion is judged against the fitted face: a point beside the hand whose fit residual is
     * large is an outlier, not occluded */
    CHECK(false_flags <= trials / 10);
    CHECK(max_deg < 3.0);
}

/* Visibility without an occluder: nothing is OCCLUDED; landmarks pushed off the face onto the wall
 * are OFF_SURFACE, a face bulging 20 mm out of the model (a bigger nose) gives OUTLIERs; neither is
 * occlusion. */
TEST(pose_visibility_no_occluder)
{
    need_mesh();
    uint32_t seed = 303;
    int trials = 40, occl = 0, outl = 0, off = 0, off_jaw = 0, occl_jaw = 0, occl_nose = 0, outl_nose = 0;
    for (int trial = 0; trial < trials; trial++) {
        struct scene s;
        random_scene(&s, &seed, 0.5);
        syn_render(depth, &mesh, s.r, s.t, cam, 2500, 1.5, 0.02, &seed);
        struct pose_result res;
        struct ref_pose ref;
        double deg, mm;
        run_capture(&s, 1, &res, &ref, &deg, &mm);
        for (int i = 0; i < POSE_POINTS; i++) {
            occl += (res.flags[i] & POSE_PT_OCCLUDED) != 0;
            outl += (res.flags[i] & POSE_PT_OUTLIER) != 0;
            off += (res.flags[i] & POSE_PT_OFF_SURFACE) != 0;
            CHECK_EQ_INT(res.flags[i] & (POSE_PT_OCCLUDED | POSE_PT_OFF_SURFACE),
                         ref.flags[i] & (POSE_PT_OCCLUDED | POSE_PT_OFF_SURFACE));
        }
        /* the jaw contour (0..16) moved outwards by 0.25 IOD, past the silhouette onto the wall */
        struct scene j = s;
        double iod = hypot(s.px[45][0] - s.px[36][0], s.px[45][1] - s.px[36][1]);
        for (int i = 0; i <= 16; i++) {
            double dx = s.px[i][0] - s.px[30][0], dy = s.px[i][1] - s.px[30][1], l = hypot(dx, dy);
            j.px[i][0] = s.px[i][0] + 0.25 * iod * dx / l;
            j.px[i][1] = s.px[i][1] + 0.25 * iod * dy / l;
            j.q8[i].x = (int32_t)lround(j.px[i][0] * 256);
            j.q8[i].y = (int32_t)lround(j.px[i][1] * 256);
            j.px[i][0] = j.q8[i].x / 256.0;
            j.px[i][1] = j.q8[i].y / 256.0;
        }
        run_capture(&j, 1, &res, &ref, &deg, &mm);
        for (int i = 0; i <= 16; i++) {
            off_jaw += (res.flags[i] & POSE_PT_OFF_SURFACE) != 0;
            occl_jaw += (res.flags[i] & POSE_PT_OCCLUDED) != 0;
        }
        /* the nose (27..35) 20 mm nearer than the model's: misfit, not occlusion */
        syn_render(depth, &mesh, s.r, s.t, cam, 2500, 1.5, 0.02, &seed);
        uint16_t zn[9];
        for (int i = 27; i <= 35; i++) { /* the rendered depth at the point (a neighbour if it dropped out) */
            long u = lround(s.px[i][0]), v = lround(s.px[i][1]);
            zn[i - 27] = 0;
            for (int k = 0; k < 9 && !zn[i - 27]; k++) zn[i - 27] = depth[(v + k / 3 - 1) * SYN_W + u + k % 3 - 1];
        }
        for (int i = 27; i <= 35; i++) {
            int u = (int)lround(s.px[i][0]), v = (int)lround(s.px[i][1]);
            syn_occlude(depth, u - 2, v - 2, u + 3, v + 3, (uint16_t)(zn[i - 27] - 20));
        }
        run_capture(&s, 1, &res, &ref, &deg, &mm);
        for (int i = 27; i <= 35; i++) {
            occl_nose += (res.flags[i] & POSE_PT_OCCLUDED) != 0;
            outl_nose += (res.flags[i] & POSE_PT_OUTLIER) != 0;
        }
    }
    NOTE("no occluder, %d captures: %d points occluded, %d outliers, %d off the surface", trials, occl, outl, off);
    NOTE("jaw contour pushed onto the wall: %d of %d off the surface, %d occluded; nose 20 mm proud: %d of %d outliers, "
         "%d occluded", off_jaw, trials * 17, occl_jaw, outl_nose, trials * 9, occl_nose);
    CHECK_EQ_INT(occl, 0);
    /* Known: at |yaw| > 30 deg the far-side points already lie behind the face's own nose or cheek
     * (the synthetic landmarks are the hidden mesh vertices); moved or bumped further they can pass
     * both occlusion tests (a few per hundred) */
    CHECK(occl_jaw <= trials / 10);
    CHECK(off_jaw >= trials * 17 * 8 / 10);
    CHECK(occl_nose <= trials / 10);
    CHECK(outl_nose >= trials * 9 / 3);
}

TEST(pose_depth_missing_falls_back)
{
    need_mesh();
    uint32_t seed = 9;
    struct scene s;
    make_scene(&s, 15 * DEG, -10 * DEG, 5 * DEG, 30, -20, 800, 0.3, &seed);
    memset(depth, 0, sizeof depth);
    struct avb_depth d = { depth, SYN_W, SYN_H, SYN_W };
    struct pose_result res;
    CHECK_EQ_INT(pose_estimate(&pose_canon68, &pp, &pcam, s.q8, &d, &res), 0);
    CHECK_EQ_INT(res.method, POSE_PNP);
    CHECK_EQ_INT(res.face_z_mm_q4, 0);
    CHECK_NEAR(q16_to_double(res.yaw_q16) / DEG, 15, 4);
    CHECK_NEAR(q16_to_double(res.pitch_q16) / DEG, -10, 4);
    CHECK_NEAR(q16_to_double(res.roll_q16) / DEG, 5, 4);
    CHECK_NEAR(res.t_mm_q4[2] / 16.0, 800, 15);
}

TEST(pose_no_allocation)
{
    need_mesh();
    uint32_t seed = 21;
    struct scene s;
    make_scene(&s, -20 * DEG, 8 * DEG, -6 * DEG, -40, 25, 700, 0.5, &seed);
    syn_render(depth, &mesh, s.r, s.t, cam, 0, 1.5, 0.02, &seed);
    struct avb_depth d = { depth, SYN_W, SYN_H, SYN_W };
    struct pose_result a, b;
    alloc_count_arm();
    int ra = pose_estimate(&pose_canon68, &pp, &pcam, s.q8, &d, &a);
    int rb = pose_estimate(&pose_canon68, &pp, &pcam, s.q8, NULL, &b);
    alloc_count_disarm();
    CHECK_EQ_INT(alloc_count_allocations(), 0);
    CHECK_EQ_INT(ra, 0);
    CHECK_EQ_INT(rb, 0);
    CHECK_EQ_INT(a.method, POSE_KABSCH);
    CHECK_EQ_INT(b.method, POSE_PNP);
}

TEST(pose_bad_arguments)
{
    struct lm_px_q8 pts[POSE_POINTS] = { { 0, 0 } };
    struct pose_result r;
    struct pose_params bad = pp;
    bad.depth_radius = 9;
    CHECK_EQ_INT(pose_estimate(&pose_canon68, &bad, &pcam, pts, NULL, &r), -EINVAL);
    CHECK_EQ_INT(pose_estimate(NULL, &pp, &pcam, pts, NULL, &r), -EINVAL);
    CHECK_EQ_INT(pose_estimate(&pose_canon68, &pp, &pcam, NULL, NULL, &r), -EINVAL);
    /* all landmarks on one pixel: degenerate, no pose */
    CHECK(pose_estimate(&pose_canon68, &pp, &pcam, pts, NULL, &r) < 0);
}

int main(void)
{
    syn_cam_kinect(cam);
    pose_camera_kinect(&pcam);
    pose_params_default(&pp);
    RUN(canon_table);
    RUN(la_solve_random);
    RUN(jacobi4_eigen);
    RUN(euler_round_trip);
    RUN(kabsch_exact_and_weighted);
    RUN(pose_depth_synthetic);
    RUN(pose_depth_pure_kabsch);
    RUN(pose_pnp_synthetic);
    RUN(pose_occluder_flagged);
    RUN(pose_visibility_no_occluder);
    RUN(pose_depth_missing_falls_back);
    RUN(pose_no_allocation);
    RUN(pose_bad_arguments);
    return test_summary();
}
