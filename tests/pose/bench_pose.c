/* SPDX-License-Identifier: Apache-2.0 */
/* bench_pose — head-pose error on synthetic captures with known pose (the canonical mesh posed,
 * rendered to a Kinect-like depth map, landmarks with 0.5 px noise), with and without depth and
 * with a hand over the mouth, and the time per face of pose_estimate (fixed) vs ref_estimate
 * (double), interleaved in one run. Prints figures; asserts nothing. */
#include <stdio.h>
#include <string.h>
#include <time.h>
#include "pose/pose.h"
#include "ref_pose.h"
#include "synth.h"

#ifndef POSE_BUILD_DIR
#define POSE_BUILD_DIR "build"
#endif
#define DEG (M_PI / 180)
#define N_CAPTURES 200

static struct syn_mesh mesh;
static uint16_t depth[SYN_W * SYN_H];

struct capture { double r[3][3], t[3], ang[3]; struct lm_px_q8 q8[POSE_POINTS]; double px[POSE_POINTS][2]; };

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void make_capture(struct capture *c, uint32_t *seed, const double cam[4])
{
    c->ang[0] = (syn_uniform(seed) * 2 - 1) * 40 * DEG;
    c->ang[1] = (syn_uniform(seed) * 2 - 1) * 25 * DEG;
    c->ang[2] = (syn_uniform(seed) * 2 - 1) * 20 * DEG;
    double tz = 550 + syn_uniform(seed) * 650;
    c->t[0] = (syn_uniform(seed) * 2 - 1) * 0.25 * tz;
    c->t[1] = (syn_uniform(seed) * 2 - 1) * 0.18 * tz;
    c->t[2] = tz;
    ref_rot_from_euler(c->ang[0], c->ang[1], c->ang[2], c->r);
    syn_project(pose_canon68_mm, POSE_POINTS, c->r, c->t, cam, c->px, NULL);
    for (int i = 0; i < POSE_POINTS; i++) {
        c->q8[i].x = (int32_t)lround((c->px[i][0] + 0.5 * syn_gauss(seed)) * 256);
        c->q8[i].y = (int32_t)lround((c->px[i][1] + 0.5 * syn_gauss(seed)) * 256);
        c->px[i][0] = c->q8[i].x / 256.0;
        c->px[i][1] = c->q8[i].y / 256.0;
    }
}

int main(void)
{
    if (syn_mesh_load(&mesh, POSE_BUILD_DIR)) {
        printf("bench_pose: %s/mesh/face468.obj absent, nothing to measure\n", POSE_BUILD_DIR);
        return 0;
    }
    double cam[4];
    syn_cam_kinect(cam);
    struct pose_camera pc;
    pose_camera_kinect(&pc);
    struct pose_params pp;
    pose_params_default(&pp);
    const char *names[4] = { "depth (Kabsch + refine)", "no depth (PnP)", "depth + hand over mouth", "depth, pure Kabsch" };
    printf("head pose on %d synthetic captures: yaw +-40, pitch +-25, roll +-20 deg, z 550..1200 mm, "
           "landmark noise 0.5 px, depth noise 1.5 mm + 2%% dropouts\n", N_CAPTURES);
    printf("%-26s %9s %9s %9s %9s %9s %9s %12s %12s\n", "case", "rot mean", "rot max", "ang max", "t mean", "t max",
           "fix-dbl", "fixed us", "double us");
    for (int mode = 0; mode < 4; mode++) {
        pp.refine_iters = mode == 3 ? 0 : 3;
        uint32_t seed = 1000 + (uint32_t)mode;
        double sr = 0, mr = 0, ma = 0, st = 0, mt = 0, agree = 0, tf = 0, td = 0;
        int fails = 0;
        for (int k = 0; k < N_CAPTURES; k++) {
            struct capture c;
            make_capture(&c, &seed, cam);
            syn_render(depth, &mesh, c.r, c.t, cam, 2500, 1.5, 0.02, &seed);
            if (mode == 2) {
                int x0 = 10000, y0 = 10000, x1 = -1, y1 = -1;
                for (int i = 48; i < 68; i++) {
                    if (c.px[i][0] < x0) x0 = (int)c.px[i][0];
                    if (c.px[i][0] > x1) x1 = (int)c.px[i][0];
                    if (c.px[i][1] < y0) y0 = (int)c.px[i][1];
                    if (c.px[i][1] > y1) y1 = (int)c.px[i][1];
                }
                syn_occlude(depth, x0 - 6, y0 - 6, x1 + 7, y1 + 7, (uint16_t)(c.t[2] - 150));
            }
            struct avb_depth d = { depth, SYN_W, SYN_H, SYN_W };
            const struct avb_depth *dp = mode == 1 ? NULL : &d;
            struct pose_result res;
            struct ref_pose ref;
            int reps = 20, rc = 0;
            double t0 = now_s();
            for (int r = 0; r < reps; r++) rc |= pose_estimate(&pose_canon68, &pp, &pc, c.q8, dp, &res);
            double t1 = now_s();
            for (int r = 0; r < reps; r++) rc |= ref_estimate(pose_canon68_mm, &pp, cam, c.px, dp, &ref);
            double t2 = now_s();
            tf += (t1 - t0) / reps;
            td += (t2 - t1) / reps;
            if (rc) { fails++; continue; }
            double rd[3][3];
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++) rd[i][j] = q30_to_double(res.r_q30[i][j]);
            double e = ref_rot_angle(rd, c.r) / DEG, te = 0;
            for (int i = 0; i < 3; i++) te += (res.t_mm_q4[i] / 16.0 - c.t[i]) * (res.t_mm_q4[i] / 16.0 - c.t[i]);
            te = sqrt(te);
            double a[3] = { q16_to_double(res.yaw_q16), q16_to_double(res.pitch_q16), q16_to_double(res.roll_q16) };
            for (int i = 0; i < 3; i++)
                if (fabs(a[i] - c.ang[i]) / DEG > ma) ma = fabs(a[i] - c.ang[i]) / DEG;
            double ag = ref_rot_angle(rd, ref.r) / DEG;
            sr += e; st += te;
            if (e > mr) mr = e;
            if (te > mt) mt = te;
            if (ag > agree) agree = ag;
        }
        int n = N_CAPTURES - fails;
        printf("%-26s %8.2f° %8.2f° %8.2f° %6.2f mm %6.2f mm %8.4f° %12.1f %12.1f%s\n", names[mode], sr / n, mr, ma, st / n,
               mt, agree, tf / N_CAPTURES * 1e6, td / N_CAPTURES * 1e6, fails ? " (some failed)" : "");
    }
    printf("rot = angle of R_est^T R_true; ang = worst single yaw/pitch/roll error; fix-dbl = worst angle between "
           "the fixed and the double result; times per face (lift + fits), this machine\n");
    return 0;
}
