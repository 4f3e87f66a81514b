/* SPDX-License-Identifier: Apache-2.0 */
/* test_track_expr.c — landmark accuracy of the face stages on a real expression video
 * (../shared/data/faces/expression-video/default.wmv: OpenFace's sample, 640x480, 15 fps, 288
 * frames, one person making expressions): every frame decoded by src/input as `avatarbox run
 * --input` does, run through faces_frame as the loop runs it for a video file (HOG detector on its
 * schedule, tracking, re-anchoring, one-euro smoothing), against dlib 19.24's own HOG detector and
 * 68-point shape predictor run fresh on every frame (build/tools/trk_clip_oracle, cached in
 * build/test-data/track/). Error per frame: NME = mean distance of the 68 points to dlib's, in
 * dlib's outer inter-ocular distance (points 36-45). Checks: median NME <= 2 % and no frame above
 * 10 % over the frames where dlib finds the face, for the published (smoothed) points, and our
 * fraction of frames with a face >= dlib's. A frame where dlib's own fresh fit jumps off its
 * neighbours (ref_outlier: more than 10 % IOD from the midpoints of the frames 1 and 2 either side;
 * one frame of this clip, 117, 22.7 %) is reported and left out, at most 1 % of the frames. All frames are compared (no subsampling): the test
 * takes about 15 s, the dlib reference about 15 s of CPU once. */
#include <errno.h>
#include <math.h>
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

struct ref { int n; int box[4]; float pts[LM_POINTS][2]; };
static struct ref refs[MAX_FRAMES];
static uint8_t rgb[W * H * 3], luma[W * H], avg[W * H];
static struct faces_out fo;
static double nme_s[MAX_FRAMES], nme_r[MAX_FRAMES];

static void ref_frame(void *ctx, int fr) { (void)ctx; refs[fr].n = 0; }
static void ref_face(void *ctx, int fr, const struct trk_ref_face *rf)
{
    (void)ctx;
    if (refs[fr].n) return; /* the first (largest) face */
    refs[fr].n = 1;
    memcpy(refs[fr].box, rf->box, sizeof rf->box);
    memcpy(refs[fr].pts, rf->pts, sizeof rf->pts);
}
static int load_ref(const char *path) { return trk_oracle_read(path, MAX_FRAMES, ref_frame, ref_face, NULL); }

static double nme(const struct lm_px_q8 *p, const struct ref *r)
{
    double iod = hypot(r->pts[45][0] - r->pts[36][0], r->pts[45][1] - r->pts[36][1]), e = 0;
    for (int k = 0; k < LM_POINTS; k++) e += hypot(p[k].x / 256.0 - r->pts[k][0], p[k].y / 256.0 - r->pts[k][1]);
    return e / (LM_POINTS * (iod > 1 ? iod : 1));
}

/* dlib's own fit off its neighbours: its points farther than 10 % IOD from the midpoint of frames
 * f-1 and f+1 and from that of f-2 and f+2 (a fresh fit from a detection at another pyramid level
 * on a blurred frame; a face moving 13 px per frame stays far below this). */
static double ref_jump(int f, int k, int n_ref)
{
    if (f - k < 0 || f + k >= n_ref || !refs[f - k].n || !refs[f + k].n || !refs[f].n) return 0;
    const struct ref *a = &refs[f - k], *b = &refs[f], *c = &refs[f + k];
    double iod = hypot(b->pts[45][0] - b->pts[36][0], b->pts[45][1] - b->pts[36][1]), e = 0;
    for (int i = 0; i < LM_POINTS; i++)
        e += hypot(b->pts[i][0] - (a->pts[i][0] + c->pts[i][0]) / 2, b->pts[i][1] - (a->pts[i][1] + c->pts[i][1]) / 2);
    return e / (LM_POINTS * (iod > 1 ? iod : 1));
}
static int ref_outlier(int f, int n_ref) { return ref_jump(f, 1, n_ref) > 0.10 && ref_jump(f, 2, n_ref) > 0.10; }

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

TEST(expression_video_against_dlib)
{
    const char *data = test_shared_data();
    if (!data) SKIP("../shared/data absent");
    char video[4200], ref[1024], cmd[12000];
    snprintf(video, sizeof video, "%s/faces/expression-video/default.wmv", data);
    struct stat sb;
    if (stat(video, &sb)) SKIP("faces/expression-video/default.wmv absent");
    snprintf(ref, sizeof ref, "%s/test-data/track/expression-video.dlib.txt", TRK_BUILD_DIR);
    if (stat(ref, &sb)) {
        snprintf(cmd, sizeof cmd, "mkdir -p %s/test-data/track && %s/tools/trk_clip_oracle '%s' '%s' '%s' >/dev/null",
                 TRK_BUILD_DIR, TRK_BUILD_DIR, TRK_LM_DAT, video, ref);
        if (system(cmd) != 0 || stat(ref, &sb)) SKIP("the dlib reference failed (build/tools/trk_clip_oracle, the dlib model)");
    }
    int n_ref = load_ref(ref);
    CHECK(n_ref > 200);
    struct faces_settings s;
    tfx_faces_settings(&s, FACES_DET_AUTO, TRK_BUILD_DIR);
    faces_settings_resolve(&s, 0); /* a video file: HOG */
    size_t bytes = 0;
    CHECK_EQ_INT(faces_arena_bytes(&s, W, H, &bytes), 0);
    void *mem = malloc(bytes);
    struct avb_arena a;
    avb_arena_init(&a, "expr", mem, bytes);
    struct faces *f = NULL;
    CHECK_EQ_INT(faces_open(&s, &a, W, H, &f), 0);
    struct inp_source *src = NULL;
    CHECK_EQ_INT(inp_open(video, W, H, &src), 0);
    if (!f || !src) { free(mem); return; }
    const char *name;
    double fps = 15;
    int frames = 0, ours = 0, theirs = 0, measured = 0, over10 = 0, worst_fr = -1, excluded = 0;
    double worst = 0;
    uint32_t ids[16];
    int n_ids = 0;
    while (frames < MAX_FRAMES && inp_next(src, rgb, &name, &fps) == 1) {
        pre_rgb_to_luma(rgb, luma, W * H);
        pre_rgb_to_avg(rgb, avg, W * H);
        const struct avb_grey gl = { luma, W, H, W }, ga = { avg, W, H, W };
        uint64_t t = (uint64_t)((double)frames * 1e9 / (fps > 0 ? fps : 15) + 0.5);
        int n = faces_frame(f, &gl, &ga, NULL, t, &fo);
        int best = -1;
        double bi = 20;
        for (int i = 0; i < n; i++) {
            int known = 0;
            for (int k = 0; k < n_ids; k++) known |= ids[k] == fo.face[i].id;
            if (!known && n_ids < 16) ids[n_ids++] = fo.face[i].id;
            if (fo.face[i].state != TRK_ACTIVE) continue;
            if (frames >= n_ref || !refs[frames].n) { best = best < 0 ? i : best; continue; }
            struct lm_box b, rb = { refs[frames].box[0], refs[frames].box[1], refs[frames].box[2], refs[frames].box[3] };
            trk_box_from_shape(fo.face[i].pts, &b);
            double v = trk_iou_pct(&b, &rb);
            if (v > bi) { bi = v; best = i; }
        }
        int have_ref = frames < n_ref && refs[frames].n;
        ours += best >= 0;
        theirs += have_ref;
        if (best >= 0 && have_ref && ref_outlier(frames, n_ref)) {
            NOTE("frame %d: dlib's fit is %.1f %% / %.1f %% off the midpoints of its neighbours (+-1, +-2 frames): not "
                 "compared (ours vs it: %.1f %%)",
                 frames, 100 * ref_jump(frames, 1, n_ref), 100 * ref_jump(frames, 2, n_ref), 100 * nme(fo.face[best].pts, &refs[frames]));
            excluded++;
        } else if (best >= 0 && have_ref) {
            nme_s[measured] = nme(fo.face[best].pts, &refs[frames]);
            nme_r[measured] = nme(fo.face[best].pts_raw, &refs[frames]);
            if (nme_s[measured] > 0.10) over10++;
            if (nme_s[measured] > worst) { worst = nme_s[measured]; worst_fr = frames; }
            measured++;
        }
        frames++;
    }
    inp_close(src);
    free(mem);
    CHECK(measured > 0);
    if (!measured) return;
    double mean_s = 0, mean_r = 0, worst_r = 0;
    for (int i = 0; i < measured; i++) {
        mean_s += nme_s[i];
        mean_r += nme_r[i];
        if (nme_r[i] > worst_r) worst_r = nme_r[i];
    }
    qsort(nme_s, (size_t)measured, sizeof nme_s[0], cmp_d);
    qsort(nme_r, (size_t)measured, sizeof nme_r[0], cmp_d);
    NOTE("expression video: %d frames at %.0f fps; a face in %d (ours) and %d (dlib); compared on %d (%d where dlib's own fit "
         "jumps left out); %d track ids", frames, fps, ours, theirs, measured, excluded, n_ids);
    NOTE("NME vs dlib (outer IOD), published smoothed points: median %.2f %%, mean %.2f %%, 95th %.2f %%, max %.2f %% "
         "(frame %d), %d frames above 10 %%",
         100 * nme_s[measured / 2], 100 * mean_s / measured, 100 * nme_s[measured * 95 / 100], 100 * worst, worst_fr, over10);
    NOTE("NME vs dlib, raw accepted fits: median %.2f %%, mean %.2f %%, 95th %.2f %%, max %.2f %%", 100 * nme_r[measured / 2],
         100 * mean_r / measured, 100 * nme_r[measured * 95 / 100], 100 * worst_r);
    CHECK(nme_s[measured / 2] <= 0.02);
    CHECK_EQ_INT(over10, 0);
    CHECK(ours >= theirs);
    CHECK_EQ_INT(measured + excluded, theirs);
    CHECK(excluded * 100 <= theirs); /* the reference is good on all but a few frames */
}

int main(void)
{
    RUN(expression_video_against_dlib);
    return test_summary();
}
