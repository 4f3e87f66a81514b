/* SPDX-License-Identifier: Apache-2.0 */
/* test_faces_propose.c — depth proposals for detection (detect/det_propose.h) on the synthetic
 * Kinect scenes as the loop sees them (registered depth dumped from the captures):
 *  - every ground-truth face of the default scene (build/default-scene/scene.txt, the first 120
 *    frames of build/default-capture.pcap) and of the four-person scene (build/test-data/scene4,
 *    150 frames of build/test-data/loop4-150.pcap) lies inside a proposal's search region, with
 *    its box side in the proposal's wide size range (and how often in the narrow one);
 *  - a face entering (the four-person scene with one person masked out, background and wall
 *    depth, until a given frame) is tracked with landmarks within a few frames;
 *  - once every visible person is tracked no detector window runs on any frame, and no
 *    full-frame slice. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "../support/test.h"
#include "dump_seq.h"
#include "core/arena.h"
#include "faces/faces.h"
#include "../support/faces_fixture.h"
#include "preprocess/preprocess.h"

#ifndef FACES_BUILD_DIR
#define FACES_BUILD_DIR "build"
#endif
#define W DS_W
#define H DS_H

static uint8_t rgb[W * H * 3], luma[W * H], avg[W * H];
static uint16_t depth_mm[W * H];
static struct ds_seq seq;
static struct ds_truth truth;
static struct faces_out fo;

/* 1 when the truth box (x y w h) lies inside a proposal's region and its side is within the
 * proposal's size range (narrow: 0.92..1.08, wide 0.7..1.5 of the expected side) */
static double off_min[3] = { 9, 9, 9 }, off_max[3] = { -9, -9, -9 };
static int covered(const struct det_proposal *pr, int n, const int *box, int *narrow)
{
    int ok = 0;
    for (int k = 0; k < n; k++) {
        double e = pr[k].face_px * 282 / 256.0;
        double o[3] = { (box[0] + box[2] / 2.0 - pr[k].cx) / e, (box[1] - pr[k].top) / e, box[2] / e };
        if (fabs(o[0]) > 1 || fabs(o[1]) > 1) continue;
        for (int j = 0; j < 3; j++) { if (o[j] < off_min[j]) off_min[j] = o[j]; if (o[j] > off_max[j]) off_max[j] = o[j]; }
    }
    *narrow = 0;
    for (int k = 0; k < n; k++) {
        struct lm_box roi;
        int32_t e;
        faces_proposal_region(&pr[k], W, H, &roi, &e);
        int inside = box[0] >= roi.left && box[1] >= roi.top && box[0] + box[2] - 1 <= roi.right &&
                     box[1] + box[3] - 1 <= roi.bottom;
        if (!inside) continue;
        if (box[2] * 10 >= e * 7 && box[2] * 10 <= e * 15) ok = 1;
        if (box[2] * 100 >= e * 92 && box[2] * 100 <= e * 108) *narrow = 1;
    }
    return ok;
}

struct cover_stats { int frames, faces, covered, narrow, props, extra; };

static int cover_run(const char *dir, const char *truth_path, int loop, struct cover_stats *cs)
{
    memset(cs, 0, sizeof *cs);
    if (ds_open(&seq, dir) || ds_truth_load(&truth, truth_path)) return -ENOENT;
    size_t bytes = 1u << 20;
    void *mem = malloc(bytes);
    struct avb_arena a;
    avb_arena_init(&a, "propose test", mem, bytes);
    struct det_prop *pp;
    if (det_propose_init(&a, W, H, &pp)) { free(mem); return -ENOMEM; }
    struct det_prop_params p;
    det_prop_params_default(&p);
    int have = 0, video = 0;
    for (int i = 0; i < seq.n; i++) {
        int r = ds_entry(&seq, i, rgb, depth_mm, &have);
        if (r <= 0) continue;
        int fr = loop ? video % truth.n_frames : video;
        video++;
        if (!have || fr >= truth.n_frames) continue;
        struct det_proposal pr[DET_MAX_PROPOSALS];
        const struct avb_depth d = { depth_mm, W, H, W };
        int n = det_propose(pp, &d, &p, pr, DET_MAX_PROPOSALS, NULL);
        cs->frames++;
        cs->props += n;
        int hits = 0;
        for (int k = 0; k < DS_TRUTH_MAX && truth.box[fr][k][2]; k++) {
            int nar;
            cs->faces++;
            int c = covered(pr, n, truth.box[fr][k], &nar);
            cs->covered += c;
            cs->narrow += nar;
            hits++;
            if (!c && cs->faces - cs->covered <= 3)
                NOTE("  %s frame %d: truth box %d %d %d %d not covered (%d proposals; first: cx %d top %d face %d px z %d)",
                     dir, fr, truth.box[fr][k][0], truth.box[fr][k][1], truth.box[fr][k][2], truth.box[fr][k][3], n,
                     n ? pr[0].cx : 0, n ? pr[0].top : 0, n ? pr[0].face_px : 0, n ? pr[0].z_mm : 0);
        }
        if (n > hits) cs->extra += n - hits;
    }
    free(mem);
    return 0;
}

TEST(proposals_cover_every_truth_face)
{
    struct cover_stats cs[2];
    char dir[600], tp[600];
    static const struct { const char *dump, *truth; int loop; const char *what; } sc[2] = {
        { "test-data/faces/default-dump", "default-scene/scene.txt", 0, "default scene (1 person, 120 frames)" },
        { "test-data/track/scene4-dump", "test-data/scene4/scene.txt", 1, "four-person scene (150 frames)" } };
    for (int c = 0; c < 2; c++) {
        snprintf(dir, sizeof dir, "%s/%s", FACES_BUILD_DIR, sc[c].dump);
        snprintf(tp, sizeof tp, "%s/%s", FACES_BUILD_DIR, sc[c].truth);
        if (cover_run(dir, tp, sc[c].loop, &cs[c])) SKIP("a scene dump or its truth is absent (make test makes them)");
        NOTE("%s: %d frames with depth, %d truth faces, %d inside a proposal's region and size range (%d in the narrow "
             "0.92..1.08 range), %.2f proposals per frame, %d proposals on no face",
             sc[c].what, cs[c].frames, cs[c].faces, cs[c].covered, cs[c].narrow, cs[c].frames ? (double)cs[c].props / cs[c].frames : 0,
             cs[c].extra);
        NOTE("  in expected box sides: truth box centre %.2f..%.2f from cx, its top %.2f..%.2f below the head top, its side "
             "%.2f..%.2f", off_min[0], off_max[0], off_min[1], off_max[1], off_min[2], off_max[2]);
        for (int j = 0; j < 3; j++) { off_min[j] = 9; off_max[j] = -9; }
        CHECK(cs[c].frames >= 100);
        CHECK_EQ_INT(cs[c].covered, cs[c].faces);
        CHECK(cs[c].narrow * 10 >= cs[c].faces * 9);
        CHECK_EQ_INT(cs[c].extra, 0);
    }
}

static int open_faces_with(struct faces **f, struct avb_arena *a, void **mem, int detector);
static int open_faces(struct faces **f, struct avb_arena *a, void **mem) { return open_faces_with(f, a, mem, FACES_DET_HAAR); }
static int open_faces_with(struct faces **f, struct avb_arena *a, void **mem, int detector)
{
    struct faces_settings s;
    tfx_faces_settings(&s, detector, FACES_BUILD_DIR);
    return tfx_faces_open(&s, W, H, "propose faces", a, mem, f);
}

/* The bottom-right person of the four-person scene hidden: the backdrop colour and the wall. */
static void mask_quadrant(void)
{
    for (int y = H / 2; y < H; y++)
        for (int x = W / 2; x < W; x++) {
            uint8_t *p = rgb + ((size_t)y * W + x) * 3;
            p[0] = 78; p[1] = 84; p[2] = 92;
            if (depth_mm[(size_t)y * W + x]) depth_mm[(size_t)y * W + x] = 2600;
        }
}

static int in_quadrant(const struct faces_face *o)
{
    int cx = (o->box.left + o->box.right) / 2, cy = (o->box.top + o->box.bottom) / 2;
    return cx >= W / 2 && cy >= H / 2;
}

TEST(a_face_entering_is_found_and_tracked_faces_cost_no_windows)
{
    char dir[600];
    snprintf(dir, sizeof dir, "%s/test-data/track/scene4-dump", FACES_BUILD_DIR);
    if (ds_open(&seq, dir)) SKIP("build/test-data/track/scene4-dump absent (make test makes it)");
    struct faces *f;
    struct avb_arena a;
    void *mem = NULL;
    CHECK_EQ_INT(open_faces(&f, &a, &mem), 0);
    if (!mem) return;
    const int enter = 60;
    int have = 0, video = 0, first3 = -1, found = -1, steady = 0, steady_windows = 0, steady_slices = 0, all4 = 0;
    int det_frames = 0, slices = 0, prev_n = 0;
    for (int i = 0; i < seq.n; i++) {
        int r = ds_entry(&seq, i, rgb, depth_mm, &have);
        if (r <= 0) continue;
        if (video < enter) mask_quadrant();
        pre_rgb_to_luma(rgb, luma, W * H);
        pre_rgb_to_avg(rgb, avg, W * H);
        const struct avb_grey gl = { luma, W, H, W }, ga = { avg, W, H, W };
        const struct avb_depth dv = { have ? depth_mm : NULL, W, H, W };
        int n = faces_frame(f, &gl, &ga, &dv, (uint64_t)video * 33333333ull, &fo);
        int act = 0, quad = 0;
        for (int k = 0; k < n; k++) {
            act += fo.face[k].state == TRK_ACTIVE;
            quad |= fo.face[k].state == TRK_ACTIVE && in_quadrant(&fo.face[k]);
        }
        if (first3 < 0 && act >= 3) first3 = video;
        if (video >= enter && found < 0 && quad) found = video;
        all4 += n == 4;
        det_frames += fo.detected;
        slices += fo.full_slice;
        /* every visible person tracked: before the entry 3 tracked, after it 4 */
        if (fo.full_slice) NOTE("  frame %d: full-frame slice (%d proposals, %d not on a track)", video, fo.proposals, fo.proposals_new);
        if (have && first3 >= 0 && first3 < video && n == prev_n && (video < enter ? act >= 3 : act == 4)) {
            steady++;
            steady_windows += (int)fo.det.windows;
            steady_slices += fo.full_slice;
        }
        prev_n = n;
        video++;
    }
    NOTE("four-person scene, bottom-right person entering at frame %d: 3 faces tracked from frame %d, the fourth from "
         "frame %d (%d frames after entering), 4 faces in %d of %d frames; detector ran in %d frames (%d full-frame slices); "
         "%d frames with every visible person tracked: %d windows, %d full-frame slices",
         enter, first3, found, found - enter, all4, video, det_frames, slices, steady, steady_windows, steady_slices);
    CHECK(first3 >= 0 && first3 <= 3);
    CHECK(found >= enter && found - enter <= 3);
    CHECK(steady >= video / 2);
    CHECK_EQ_INT(steady_windows, 0);
    CHECK_EQ_INT(steady_slices, 0);
    free(mem);
}

/* RGB only (the default scene's frames without depth, the person hidden until frame 45): the
 * detector's schedule finds the face within a third of a second (10 frames at 30 fps), and HOG
 * (a whole pyramid per run) does not run on every frame. */
TEST(rgb_only_schedule_finds_a_new_face_within_a_third_of_a_second)
{
    char dir[600];
    snprintf(dir, sizeof dir, "%s/test-data/faces/default-dump", FACES_BUILD_DIR);
    if (ds_open(&seq, dir)) SKIP("build/test-data/faces/default-dump absent (make test makes it)");
    static const int dets[2] = { FACES_DET_HOG, FACES_DET_HAAR };
    for (int c = 0; c < 2; c++) {
        struct faces *f;
        struct avb_arena a;
        void *mem = NULL;
        CHECK_EQ_INT(open_faces_with(&f, &a, &mem, dets[c]), 0);
        if (!mem) return;
        const int enter = 45;
        int have = 0, video = 0, found = -1, runs = 0;
        for (int i = 0; i < seq.n && video < enter + 30; i++) {
            int r = ds_entry(&seq, i, rgb, depth_mm, &have);
            if (r <= 0) continue;
            if (video < enter) memset(rgb, 80, sizeof rgb);
            pre_rgb_to_luma(rgb, luma, W * H);
            pre_rgb_to_avg(rgb, avg, W * H);
            const struct avb_grey gl = { luma, W, H, W }, ga = { avg, W, H, W };
            int n = faces_frame(f, &gl, &ga, NULL, (uint64_t)video * 33333333ull, &fo);
            runs += fo.detected && video < enter;
            for (int k = 0; k < n && found < 0 && video >= enter; k++)
                if (fo.face[k].state == TRK_ACTIVE) found = video;
            video++;
        }
        NOTE("RGB only, %s: the face entering at frame %d has landmarks at frame %d (%d frames later; 1/3 s = 10 frames); "
             "the detector ran on %d of the %d empty frames before",
             c ? "Haar (budgeted sweep)" : "HOG (whole pyramid per run)", enter, found, found - enter, runs, enter);
        CHECK(found >= enter && found - enter <= 10);
        if (c == 0) CHECK(runs <= enter / 8 + 1);
        free(mem);
    }
}

int main(void)
{
    RUN(proposals_cover_every_truth_face);
    RUN(a_face_entering_is_found_and_tracked_faces_cost_no_windows);
    RUN(rgb_only_schedule_finds_a_new_face_within_a_third_of_a_second);
    return test_summary();
}
