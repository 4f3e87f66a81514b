/* SPDX-License-Identifier: Apache-2.0 */
/* test_track_video.c — the tracker on a real clip with the real stages: OpenFace's expression
 * sample (../shared/data/faces/expression-video/default.wmv, 640x480, 15 fps, one person), decoded
 * once by trk_video_decode; the Haar detector (build/models/face_cascade.bin) finds the face, the
 * fixed-point ERT (build/models/lm68.bin) fits it under the boxes the tracker derives from the
 * previous landmarks. Checks one stable id over the clip, the landmark-derived box against the
 * detector's converted box, and no allocation in the per-frame loop. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "../support/alloc_count.h"
#include "../support/test.h"
#include "core/arena.h"
#include "detect/detect.h"
#include "landmarks/landmarks.h"
#include "track/track.h"
#include "pose/pose.h"

#ifndef TRK_BUILD_DIR
#define TRK_BUILD_DIR "build"
#endif
#define W 640
#define H 480
#define MAX_FRAMES 400

static uint8_t *frames;
static int n_frames;

static const char *load_clip(void)
{
    static char why[9000];
    const char *data = test_shared_data();
    if (!data) return "../shared/data absent";
    char src[4200], out[1024], cmd[9000];
    snprintf(src, sizeof src, "%s/faces/expression-video/default.wmv", data);
    snprintf(out, sizeof out, "%s/test-data/track/expression.grey", TRK_BUILD_DIR);
    struct stat st;
    if (stat(src, &st)) return "default.wmv absent";
    if (stat(out, &st)) {
        snprintf(cmd, sizeof cmd, "mkdir -p %s/test-data/track && %s/tools/trk_video_decode '%s' '%s' >/dev/null",
                 TRK_BUILD_DIR, TRK_BUILD_DIR, src, out);
        if (system(cmd) != 0 || stat(out, &st)) {
            snprintf(why, sizeof why, "decoding %s failed (is %s/tools/trk_video_decode built?)", src, TRK_BUILD_DIR);
            return why;
        }
    }
    n_frames = (int)(st.st_size / (W * H));
    if (n_frames > MAX_FRAMES) n_frames = MAX_FRAMES;
    frames = malloc((size_t)n_frames * W * H);
    FILE *f = fopen(out, "rb");
    if (!frames || !f || fread(frames, (size_t)W * H, (size_t)n_frames, f) != (size_t)n_frames) {
        if (f) fclose(f);
        return "cannot read the decoded clip";
    }
    fclose(f);
    return NULL;
}

TEST(real_clip_one_stable_id)
{
    const char *why = load_clip();
    if (why) SKIP(why);
    char lm_path[1024], det_path[1024];
    snprintf(lm_path, sizeof lm_path, "%s/models/lm68.bin", TRK_BUILD_DIR);
    snprintf(det_path, sizeof det_path, "%s/models/face_cascade.bin", TRK_BUILD_DIR);
    size_t need = 0;
    if (lm_model_arena_bytes(lm_path, &need)) SKIP("build/models/lm68.bin absent");
    size_t size = need + (16u << 20);
    void *mem = malloc(size);
    struct avb_arena a;
    avb_arena_init(&a, "trkvideo", mem, size);
    struct lm_model *lm;
    struct det_model *dm;
    struct det *det;
    CHECK_EQ_INT(lm_model_load(lm_path, &a, &lm), 0);
    if (det_model_load_file(det_path, &a, &dm)) SKIP("build/models/face_cascade.bin absent");
    CHECK_EQ_INT(det_init(dm, &a, W, H, &det), 0);
    struct det_params dp;
    det_params_default(&dp, dm);
    dp.min_size = 60;
    struct trk_params tp;
    trk_params_default(&tp);
    struct trk t;
    CHECK_EQ_INT(trk_init(&t, &tp), 0);
    uint32_t ids[16] = { 0 };
    int n_ids = 0, tracked = 0, first = -1, checks = 0, iou_sum = 0, iou_min = 100;
    int32_t side_min = 1 << 30, side_max = 0;
    struct pose_params pp;
    pose_params_default(&pp);
    struct pose_camera cam;
    pose_camera_kinect(&cam); /* the clip's camera is unknown: a 525 px focal length is a guess */
    double ang_max = 0, jump_max = 0, prev[3] = { 0, 0, 0 }, z_min = 1e9, z_max = 0;
    int n_pose = 0, pose_fail = 0;
    alloc_count_arm();
    for (int fr = 0; fr < n_frames; fr++) {
        const uint8_t *g = frames + (size_t)fr * W * H;
        trk_begin(&t, (uint64_t)fr * 66666667ull); /* 15 fps */
        for (int i = 0; i < TRK_MAX_FACES; i++) {
            struct lm_box b;
            struct lm_shape s;
            if (trk_box(&t, i, &b)) continue;
            if (!lm_fit_fixed(lm, &(struct avb_grey){ g, W, H, W }, &b, &s)) trk_observe(&t, i, &s, NULL);
        }
        /* detector: every frame while nothing is tracked, else every 10th (confirmation figures) */
        if (trk_count(&t) == 0 || fr % 10 == 0) {
            struct det_box boxes[8];
            struct det_stats st;
            int n = det_detect(det, &(struct avb_grey){ g, W, H, W }, NULL, &dp, boxes, 8, &st);
            for (int k = 0; k < n; k++) {
                struct det_box d;
                det_box_to_dlib(dm, &boxes[k], &d);
                struct lm_box b = { d.x, d.y, d.x + d.w - 1, d.y + d.h - 1 };
                for (int i = 0; i < TRK_MAX_FACES; i++)
                    if (t.face[i].id) {
                        int iou = trk_iou_pct(&b, &t.face[i].box);
                        if (iou > 0) { iou_sum += iou; checks++; if (iou < iou_min) iou_min = iou; }
                    }
                struct lm_shape s;
                if (trk_is_new(&t, &b) && !lm_fit_fixed(lm, &(struct avb_grey){ g, W, H, W }, &b, &s)) trk_add(&t, &b, &s, NULL);
            }
        }
        trk_end(&t);
        for (int i = 0; i < TRK_MAX_FACES; i++) {
            const struct trk_face *f = &t.face[i];
            if (!f->id) continue;
            int known = 0;
            for (int k = 0; k < n_ids; k++) known |= ids[k] == f->id;
            if (!known && n_ids < 16) ids[n_ids++] = f->id;
            if (f->state == TRK_ACTIVE) {
                if (first < 0) first = fr;
                tracked++;
                struct pose_result pr;
                if (pose_estimate(&pose_canon68, &pp, &cam, f->smooth, NULL, &pr)) pose_fail++;
                else {
                    double a3[3] = { q16_to_double(pr.yaw_q16), q16_to_double(pr.pitch_q16), q16_to_double(pr.roll_q16) };
                    for (int k = 0; k < 3; k++) {
                        if (fabs(a3[k]) > ang_max) ang_max = fabs(a3[k]);
                        if (n_pose && fabs(a3[k] - prev[k]) > jump_max) jump_max = fabs(a3[k] - prev[k]);
                        prev[k] = a3[k];
                    }
                    double z = pr.t_mm_q4[2] / 16.0;
                    if (z < z_min) z_min = z;
                    if (z > z_max) z_max = z;
                    n_pose++;
                }
                int32_t side = f->box.right - f->box.left;
                if (side < side_min) side_min = side;
                if (side > side_max) side_max = side;
            }
        }
    }
    alloc_count_disarm();
    long allocs = alloc_count_allocations();
    NOTE("%d frames: first tracked at frame %d, tracked in %d frames, %d id(s); landmark box side %d..%d px; "
         "detector box vs track box IoU mean %d%% min %d%% over %d checks",
         n_frames, first, tracked, n_ids, side_min, side_max, checks ? iou_sum / checks : 0, iou_min, checks);
    CHECK(first >= 0 && first < 5);
    CHECK_EQ_INT(n_ids, 1);
    CHECK(tracked >= (n_frames - first) * 95 / 100);
    CHECK(checks > 10);
    CHECK(checks && iou_sum / checks >= 60); /* the landmark box rule reproduces the detector's box */
    CHECK(side_max * 10 < side_min * 14);
    NOTE("PnP on the smoothed landmarks: %d poses, %d failures, max |angle| %.1f deg, max frame-to-frame change "
         "%.2f deg, z %.0f..%.0f mm", n_pose, pose_fail, ang_max * 57.29578, jump_max * 57.29578, z_min, z_max);
    CHECK_EQ_INT(pose_fail, 0);
    CHECK(ang_max * 57.29578 < 35);   /* a person facing the camera, moving the face */
    CHECK(jump_max * 57.29578 < 8);   /* 15 fps: no jumps */
    CHECK(z_min > 300 && z_max < 1500);
    CHECK_EQ_INT(allocs, 0);
    free(mem);
}

int main(void)
{
    RUN(real_clip_one_stable_id);
    free(frames);
    return test_summary();
}
