/* SPDX-License-Identifier: Apache-2.0 */
/* test_track_clips.c — the face stages as the loop runs them (faces_frame: tracking, budgeted
 * detection, re-anchoring, pose) on real and synthetic sequences, with figures:
 *  - drift: the interview clips (../shared/data/faces/interview-clips, 320x240 at 25 fps, scaled to
 *    640x480 by src/input as `avatarbox run --input` does), every frame's tracked landmarks
 *    against dlib's HOG detector + shape predictor on that frame (build/tools/trk_clip_oracle,
 *    cached in build/test-data/track/), in outer inter-ocular distances (36-45) of dlib's shape;
 *    with re-anchoring off (faces.reanchor_frames = 0) and on;
 *  - identity: track ids used on each clip, and on the four-person synthetic scene (avb-mkscene
 *    --grid 4, 150 frames with registered depth, dumped from build/test-data/loop4-150.pcap). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "../support/test.h"
#include "core/arena.h"
#include "faces/faces.h"
#include "../support/faces_fixture.h"
#include "trk_oracle.h"
#include "input/input.h"
#include "preprocess/preprocess.h"

#define W 640
#define H 480
#define MAX_FRAMES 400
#define MAX_REF 4

static const char *k_clips[] = { "0188_03_021_al_pacino", "0294_02_004_angelina_jolie", "1034_03_006_jet_li",
                                 "1461_01_021_noam_chomsky", "1815_01_008_tony_blair" };
#define N_CLIPS (int)(sizeof k_clips / sizeof k_clips[0])

struct ref_frame { int n; struct trk_ref_face f[MAX_REF]; };
static struct ref_frame refs[MAX_FRAMES];

static uint8_t rgb[W * H * 3], luma[W * H], avg[W * H];
static uint16_t depth_mm[W * H]; /* host-endian, as avatarbox dump writes it */
static struct faces_out fo;

struct run_stats {
    int frames, ref_faces, matched, off_features, reanchors;
    double err_sum, err_max;
    uint32_t ids[64], person_ids[64];
    int n_ids, n_person_ids;   /* all ids; ids of tracks that were on dlib's face */
};

static void note_ids(struct run_stats *st, const struct faces_out *o)
{
    for (int i = 0; i < o->n; i++) {
        int known = 0;
        for (int k = 0; k < st->n_ids; k++) known |= st->ids[k] == o->face[i].id;
        if (!known && st->n_ids < 64) st->ids[st->n_ids++] = o->face[i].id;
    }
}

static int open_faces(struct faces **f, struct avb_arena *a, void **mem, int reanchor_frames, int reid_ms)
{
    struct faces_settings s;
    tfx_faces_settings(&s, FACES_DET_HAAR, TRK_BUILD_DIR);   /* the loop's detector (budgeted, depth-gated) */
    s.reanchor_frames = reanchor_frames;
    s.reid_ms = reid_ms;
    return tfx_faces_open(&s, W, H, "trkclips", a, mem, f);
}

static void oracle_frame(void *ctx, int fr) { (void)ctx; refs[fr].n = 0; }
static void oracle_face(void *ctx, int fr, const struct trk_ref_face *rf)
{
    (void)ctx;
    if (refs[fr].n < MAX_REF) refs[fr].f[refs[fr].n++] = *rf;
}
static int load_oracle(const char *path, int max_frames)
{
    memset(refs, 0, sizeof refs);
    return trk_oracle_read(path, max_frames, oracle_frame, oracle_face, NULL);
}

/* The oracle's landmarks for a clip, made once by trk_clip_oracle and cached. */
static const char *oracle_for(const char *data, const char *name, char *out, size_t len)
{
    static char why[600];
    snprintf(out, len, "%s/test-data/track/%s.dlib.txt", TRK_BUILD_DIR, name);
    struct stat st;
    if (!stat(out, &st)) return NULL;
    static char cmd[12000];
    snprintf(cmd, sizeof cmd, "mkdir -p %s/test-data/track && %s/tools/trk_clip_oracle '%s' '%s/faces/interview-clips/%s.avi' '%s' >/dev/null",
             TRK_BUILD_DIR, TRK_BUILD_DIR, TRK_LM_DAT, data, name, out);
    if (system(cmd) != 0 || stat(out, &st)) {
        snprintf(why, sizeof why, "the dlib reference of %s failed (is %s/tools/trk_clip_oracle built, %s there?)", name,
                 TRK_BUILD_DIR, TRK_LM_DAT);
        return why;
    }
    return NULL;
}

static double iou_box(const struct lm_box *a, const int b[4])
{
    struct lm_box c = { b[0], b[1], b[2], b[3] };
    return trk_iou_pct(a, &c);
}

/* Tracked landmarks of the face on the oracle's box against the oracle's, in oracle IODs. */
static void score_frame(struct run_stats *st, const struct ref_frame *rf, const struct faces_out *o)
{
    for (int r = 0; r < rf->n; r++) {
        const struct trk_ref_face *ref = &rf->f[r];
        st->ref_faces++;
        int best = -1;
        double bi = 20;
        for (int i = 0; i < o->n; i++) {
            if (o->face[i].state != TRK_ACTIVE) continue;
            struct lm_box b;
            trk_box_from_shape(o->face[i].pts, &b);
            double v = iou_box(&b, ref->box);
            if (v > bi) { bi = v; best = i; }
        }
        if (best < 0) continue;
        int known = 0;
        for (int k = 0; k < st->n_person_ids; k++) known |= st->person_ids[k] == o->face[best].id;
        if (!known && st->n_person_ids < 64) st->person_ids[st->n_person_ids++] = o->face[best].id;
        double iod = hypot(ref->pts[45][0] - ref->pts[36][0], ref->pts[45][1] - ref->pts[36][1]), e = 0;
        for (int k = 0; k < LM_POINTS; k++)
            e += hypot(o->face[best].pts[k].x / 256.0 - ref->pts[k][0], o->face[best].pts[k].y / 256.0 - ref->pts[k][1]);
        e /= LM_POINTS * (iod > 1 ? iod : 1);
        st->matched++;
        st->err_sum += e;
        if (e > st->err_max) st->err_max = e;
        st->off_features += e > 0.15;
    }
}

static int run_clip(const char *path, int n_ref, int reanchor_frames, struct run_stats *st)
{
    memset(st, 0, sizeof *st);
    struct faces *f;
    struct avb_arena a;
    void *mem = NULL;
    int r = open_faces(&f, &a, &mem, reanchor_frames, 2000);
    struct inp_source *src = NULL;
    if (!r) r = inp_open(path, W, H, &src);
    if (r) { free(mem); return r; }
    const char *name;
    double fps;
    while (st->frames < MAX_FRAMES && inp_next(src, rgb, &name, &fps) == 1) {
        pre_rgb_to_luma(rgb, luma, W * H);
        pre_rgb_to_avg(rgb, avg, W * H);
        const struct avb_grey gl = { luma, W, H, W }, ga = { avg, W, H, W };
        if (faces_frame(f, &gl, &ga, NULL, (uint64_t)st->frames * 40000000ull, &fo) < 0) { r = -EIO; break; }
        note_ids(st, &fo);
        if (st->frames < n_ref) score_frame(st, &refs[st->frames], &fo);
        st->frames++;
    }
    st->reanchors = (int)faces_reanchor_count(f);
    inp_close(src);
    free(mem);
    return r;
}

TEST(interview_clips_drift_and_ids)
{
    const char *data = test_shared_data();
    if (!data) SKIP("../shared/data absent");
    char clip[8192], oracle[1024];
    snprintf(clip, sizeof clip, "%s/faces/interview-clips/%s.avi", data, k_clips[0]);
    struct stat sb;
    if (stat(clip, &sb)) SKIP("interview clips absent");
    double tot_err[2] = { 0, 0 };
    int tot_match[2] = { 0, 0 }, tot_off[2] = { 0, 0 }, tot_ids[2] = { 0, 0 }, tot_pids[2] = { 0, 0 }, tot_ref = 0,
        tot_frames = 0;
    for (int c = 0; c < N_CLIPS; c++) {
        const char *why = oracle_for(data, k_clips[c], oracle, sizeof oracle);
        if (why) SKIP(why);
        int n_ref = load_oracle(oracle, MAX_FRAMES);
        CHECK(n_ref > 100);
        snprintf(clip, sizeof clip, "%s/faces/interview-clips/%s.avi", data, k_clips[c]);
        struct run_stats st[2];
        for (int mode = 0; mode < 2; mode++) {
            int r = run_clip(clip, n_ref, mode ? 10 : 0, &st[mode]);
            CHECK_EQ_INT(r, 0);
            tot_err[mode] += st[mode].err_sum;
            tot_match[mode] += st[mode].matched;
            tot_off[mode] += st[mode].off_features;
            tot_ids[mode] += st[mode].n_ids;
            tot_pids[mode] += st[mode].n_person_ids;
        }
        tot_ref += st[0].ref_faces;
        tot_frames += st[0].frames;
        NOTE("%-27s %3d frames, dlib face in %3d: re-anchoring off: tracked %3d, error mean %.3f max %.3f IOD, %3d frames "
             "> 0.15 IOD, ids %d on the face (%d in all) | on: tracked %3d, error mean %.3f max %.3f, %3d > 0.15, ids %d (%d), "
             "%d re-anchors",
             k_clips[c], st[0].frames, st[0].ref_faces, st[0].matched, st[0].matched ? st[0].err_sum / st[0].matched : 0,
             st[0].err_max, st[0].off_features, st[0].n_person_ids, st[0].n_ids, st[1].matched,
             st[1].matched ? st[1].err_sum / st[1].matched : 0, st[1].err_max, st[1].off_features, st[1].n_person_ids,
             st[1].n_ids, st[1].reanchors);
        CHECK_EQ_INT(st[1].n_person_ids, 1); /* one speaker, one id */
    }
    double m0 = tot_match[0] ? tot_err[0] / tot_match[0] : 1, m1 = tot_match[1] ? tot_err[1] / tot_match[1] : 1;
    NOTE("all clips, %d frames, dlib face in %d: off: tracked %d, error mean %.3f IOD, %d frames off the features "
         "(> 0.15 IOD), %d ids on the faces (%d in all) | on: tracked %d, error mean %.3f IOD, %d off, %d ids (%d)",
         tot_frames, tot_ref, tot_match[0], m0, tot_off[0], tot_pids[0], tot_ids[0], tot_match[1], m1, tot_off[1],
         tot_pids[1], tot_ids[1]);
    CHECK(m1 < m0);
    CHECK(m1 < 0.08);
    CHECK(tot_off[1] * 3 <= tot_off[0] * 2);
    CHECK(tot_match[1] >= tot_match[0]);
}

/* ---- the four-person scene: registered depth and RGB dumped from the capture ---- */

static int read_pnm(const char *path, int want_max, void *dst, size_t bytes)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return -ENOENT;
    char magic[3] = { 0 };
    int w, h, mx;
    int ok = fscanf(fp, "%2s %d %d %d", magic, &w, &h, &mx) == 4 && fgetc(fp) != EOF && w == W && h == H &&
             (want_max ? mx == want_max : 1) && fread(dst, 1, bytes, fp) == bytes;
    fclose(fp);
    return ok ? 0 : -EINVAL;
}

static int cmp_stamp(const void *a, const void *b) { return strcmp(*(char *const *)a + 2, *(char *const *)b + 2); }

TEST(four_person_scene_ids)
{
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/test-data/track/scene4-dump", TRK_BUILD_DIR);
    struct stat sb;
    char idx[1100];
    snprintf(idx, sizeof idx, "%s/INDEX.txt", dir);
    if (stat(idx, &sb)) SKIP("build/test-data/track/scene4-dump absent (make test dumps build/test-data/loop4-150.pcap)");
    FILE *fp = fopen(idx, "r");
    CHECK(fp != NULL);
    if (!fp) return;
    static char names[700][128];
    static char *order[700];
    int n = 0;
    while (n < 700 && fscanf(fp, "%127s", names[n]) == 1) {
        if ((names[n][0] == 'r' || names[n][0] == 'd') && names[n][1] == '-') { order[n] = names[n]; n++; }
    }
    fclose(fp);
    /* depth and video in timestamp order (the names after the kind letter): each video frame with
     * the latest depth frame before it, as the loop pairs them */
    qsort(order, (size_t)n, sizeof order[0], cmp_stamp);
    static const struct { int reanchor, reid; const char *what; } cfg[3] = {
        { 0, 0, "re-anchoring and re-identification off" }, { 10, 0, "re-anchoring on" }, { 10, 2000, "both on" } };
    int ids[3] = { 0, 0, 0 }, fours[3] = { 0, 0, 0 }, video = 0;
    for (int c = 0; c < 3; c++) {
        struct faces *f;
        struct avb_arena a;
        void *mem = NULL;
        CHECK_EQ_INT(open_faces(&f, &a, &mem, cfg[c].reanchor, cfg[c].reid), 0);
        if (!mem) return;
        struct run_stats st;
        memset(&st, 0, sizeof st);
        int have_depth = 0;
        char path[1300];
        video = 0;
        for (int i = 0; i < n; i++) {
            snprintf(path, sizeof path, "%s/%s", dir, order[i]);
            if (order[i][0] == 'd') { have_depth = read_pnm(path, 65535, depth_mm, sizeof depth_mm) == 0; continue; }
            if (read_pnm(path, 255, rgb, sizeof rgb)) continue;
            pre_rgb_to_luma(rgb, luma, W * H);
            pre_rgb_to_avg(rgb, avg, W * H);
            const struct avb_grey gl = { luma, W, H, W }, ga = { avg, W, H, W };
            const struct avb_depth dv = { have_depth ? depth_mm : NULL, W, H, W };
            faces_frame(f, &gl, &ga, &dv, (uint64_t)video * 33333333ull, &fo);
            note_ids(&st, &fo);
            fours[c] += fo.n == 4;
            video++;
        }
        ids[c] = st.n_ids;
        NOTE("four-person scene, %s: %d video frames, 4 faces in %d, %d track ids, %u re-anchors", cfg[c].what, video,
             fours[c], ids[c], faces_reanchor_count(f));
        free(mem);
    }
    CHECK(video >= 140);
    CHECK_EQ_INT(ids[2], 4);
    CHECK(fours[2] >= video - 15); /* the first sweep of the budgeted detector takes about 10 frames */
}

int main(void)
{
    RUN(four_person_scene_ids);
    RUN(interview_clips_drift_and_ids);
    return test_summary();
}
