/* SPDX-License-Identifier: Apache-2.0 */
#include "faces/faces.h"
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "core/log.h"
#include "core/paths.h"

#define M "faces"

struct faces {
    struct faces_settings s;
    int w, h;
    struct lm_model *lm;
    struct det_model *dm;
    struct det *det;
    struct det_params dp;
    struct det *det_roi;          /* re-anchoring's own detector */
    struct hog_model *hm;  /* faces.detector = hog */
    struct hog *hog;
    struct hog_params hp;
    struct trk trk;
    struct pose_params pp;
    struct pose_camera cam;
};

int faces_model_path(const struct faces_settings *s, const char *name, char *buf, size_t len)
{
    return avb_path_find(AVB_PATH_MODELS, s->models, name, buf, len, NULL);
}

void faces_settings_resolve(struct faces_settings *s, int kinect)
{
    if (s->detector == FACES_DET_AUTO) s->detector = kinect ? FACES_DET_HAAR : FACES_DET_HOG;
}

static long file_bytes(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

/* The landmark model (its header's size), the detector blob (read whole, then parsed into about as
 * much again), the detector's integral images (two (w+1)(h+1) int32 planes) and row buffers, the
 * tracker and pose state (in struct faces), and a margin for alignment. */
int faces_arena_bytes(const struct faces_settings *s, int w, int h, size_t *bytes)
{
    char path[AVB_PATH_MAX];
    size_t lm = 0;
    int r = faces_model_path(s, FACES_LM_MODEL, path, sizeof path);
    if (r || (r = lm_model_arena_bytes(path, &lm)) != 0) return r;
    if ((r = faces_model_path(s, FACES_DET_MODEL, path, sizeof path)) != 0) return r;
    long det = file_bytes(path);
    if (det < 0) { LOG_E(M, "%s: %s (make builds it)", path, strerror(errno)); return -errno; }
    /* two Haar detectors (the budgeted sweep and re-anchoring's region search) */
    *bytes = lm + 3 * (size_t)det + 2 * ((size_t)(w + 1) * (size_t)(h + 1) * 8 + (size_t)w * 32) + sizeof(struct faces) +
             (2u << 20);
    if (s->detector == FACES_DET_HOG) {
        /* the detector's own rule needs the model: loaded once into a scratch arena (init time) */
        if ((r = faces_model_path(s, FACES_HOG_MODEL, path, sizeof path)) != 0) return r;
        long hb = file_bytes(path);
        if (hb < 0) { LOG_E(M, "%s: %s (make builds it)", path, strerror(errno)); return -errno; }
        size_t scratch = 3 * (size_t)hb + 4096;
        void *mem = malloc(scratch);
        struct avb_arena t;
        struct hog_model *hm;
        if (!mem) return -ENOMEM;
        avb_arena_init(&t, "faces hog sizing", mem, scratch);
        r = hog_model_load_file(path, &t, &hm);
        if (!r) *bytes += scratch + hog_arena_bytes(hm, w, h, s->hog_upsample);
        free(mem);
    }
    return r;
}

int faces_open(const struct faces_settings *s, struct avb_arena *a, int w, int h, struct faces **out)
{
    *out = NULL;
    struct faces *f = AVB_ARENA_NEW(a, struct faces, 1, "faces");
    if (!f) return -ENOMEM;
    f->s = *s;
    f->w = w;
    f->h = h;
    char path[AVB_PATH_MAX];
    int r = faces_model_path(s, FACES_LM_MODEL, path, sizeof path);
    if (r || (r = lm_model_load(path, a, &f->lm)) != 0) return r;
    if ((r = faces_model_path(s, FACES_DET_MODEL, path, sizeof path)) != 0) return r;
    if ((r = det_model_load_file(path, a, &f->dm)) != 0) return r;
    if ((r = det_init(f->dm, a, w, h, &f->det)) != 0) return r;
    if ((r = det_init(f->dm, a, w, h, &f->det_roi)) != 0) return r;
    det_params_default(&f->dp, f->dm);
    f->dp.window_budget = (uint32_t)s->detect_budget;
    if (s->detector == FACES_DET_HOG) {
        if ((r = faces_model_path(s, FACES_HOG_MODEL, path, sizeof path)) != 0) return r;
        if ((r = hog_model_load_file(path, a, &f->hm)) != 0) return r;
        if ((r = hog_init(f->hm, a, w, h, s->hog_upsample, &f->hog)) != 0) return r;
        hog_params_default(&f->hp);
        f->hp.upsample = s->hog_upsample;
    }
    struct trk_params tp;
    trk_params_default(&tp);
    tp.max_faces = s->max_faces;
    tp.img_w = w;
    tp.img_h = h;
    tp.reanchor_frames = s->reanchor_frames;
    tp.reid_ms = s->reid_ms;
    if ((r = trk_init(&f->trk, &tp)) != 0) return r;
    pose_params_default(&f->pp);
    pose_camera_kinect(&f->cam);
    f->dp.fx_q4 = (uint32_t)(f->cam.fx_q8 >> 4); /* the detector's depth gating uses the same camera */
    *out = f;
    return 0;
}

void faces_reset(struct faces *f)
{
    trk_reset(&f->trk);
    det_reset_sweep(f->det);
}

void faces_set_detect_budget(struct faces *f, uint32_t windows) { f->dp.window_budget = windows; }

void faces_set_min_size(struct faces *f, int px)
{
    det_params_default(&f->dp, f->dm);
    f->dp.window_budget = (uint32_t)f->s.detect_budget;
    if (px > 0) f->dp.min_size = px;
}

static int image_ok(const struct faces *f, const struct avb_grey *luma, const struct avb_grey *avg,
                    const struct avb_depth *depth)
{
    if (!luma || !avg || !luma->px || !avg->px || luma->w != avg->w || luma->h != avg->h || luma->w > f->w ||
        luma->h > f->h || (avb_depth_present(depth) && (depth->w != luma->w || depth->h != luma->h)))
        return -EINVAL;
    return 0;
}

/* HOG boxes (dlib's rectangles, already the landmark model's convention) as detector boxes. */
static int detect_hog(struct faces *f, const struct avb_grey *luma, struct det_box *boxes, int max,
                      struct faces_out *out)
{
    struct hog_box hb[FACES_MAX_OUT];
    struct hog_stats hs;
    int n = hog_detect(f->hog, luma, &f->hp, hb, max < FACES_MAX_OUT ? max : FACES_MAX_OUT, &hs);
    memset(&out->det, 0, sizeof out->det);
    out->det.windows = hs.positions;
    out->det.scales = hs.levels;
    out->det.candidates = hs.candidates;
    out->det.dropped = hs.dropped;
    out->det.sweep_done = 1;
    out->detected = 1;
    for (int k = 0; k < n; k++)
        boxes[k] = (struct det_box){ hb[k].left, hb[k].top, hb[k].right - hb[k].left + 1, hb[k].bottom - hb[k].top + 1,
                                         0, 0 };
    return n;
}

/* Detections of this call (0 while a budgeted sweep is partial), boxes in detector order. */
static int detect(struct faces *f, const struct avb_grey *luma, const struct avb_depth *depth,
                  struct det_box *boxes, int max, struct faces_out *out)
{
    if (f->hog) return detect_hog(f, luma, boxes, max, out);
    int gated = avb_depth_present(depth) && f->s.depth_gating;
    int n = det_detect(f->det, luma, gated ? depth : NULL, &f->dp, boxes, max,
                           &out->det);
    out->detected = 1;
    return n;
}

static struct lm_box landmark_box(const struct faces *f, const struct det_box *det)
{
    struct det_box d = *det; /* HOG: already the dlib box */
    if (!f->hog) det_box_to_dlib(f->dm, det, &d);
    struct lm_box b = { d.x, d.y, d.x + d.w - 1, d.y + d.h - 1 };
    return b;
}

static void pose_of(const struct faces *f, const struct avb_depth *depth, struct faces_face *o)
{
    struct avb_depth pd = { avb_depth_present(depth) ? depth->mm : NULL, depth ? depth->w : 0, depth ? depth->h : 0,
                             depth ? depth->stride : 0 };
    o->pose_ok = pose_estimate(&pose_canon68, &f->pp, &f->cam, o->pts, pd.mm ? &pd : NULL, &o->pose) == 0;
}

int faces_frame(struct faces *f, const struct avb_grey *luma, const struct avb_grey *avg,
                const struct avb_depth *depth, uint64_t t_ns, struct faces_out *out)
{
    int r = image_ok(f, luma, avg, depth);
    if (r) return r;
    struct avb_depth td = { avb_depth_present(depth) ? depth->mm : NULL, luma->w, luma->h,
                            avb_depth_present(depth) ? depth->stride : 0 };
    const struct avb_depth *tdp = td.mm ? &td : NULL;
    struct lm_shape s;
    struct lm_box b;
    struct det_box found[TRK_MAX_FACES];
    memset(found, 0, sizeof found);
    if ((r = trk_begin(&f->trk, t_ns)) != 0) return r;
    for (int i = 0; i < TRK_MAX_FACES; i++) {
        if (trk_box(&f->trk, i, &b)) continue;
        if (lm_fit_fixed(f->lm, avg->px, avg->w, avg->h, avg->stride, &b, &s) == 0) trk_observe(&f->trk, i, &s, tdp);
    }
    struct faces_anchor fa = { &f->trk, f->det_roi, f->dm, &f->dp, f->lm, f->w, f->h, f->s.depth_gating };
    faces_anchor_frame(&fa, luma->px, avg->px, td.mm, (uint32_t)(f->cam.fx_q8 >> 4));
    memset(&out->det, 0, sizeof out->det);
    out->detected = 0;
    if (trk_detect_wanted(&f->trk)) {
        struct det_box boxes[16];
        int n = detect(f, luma, depth, boxes, 16, out);
        for (int k = 0, fitted = 0; k < n && fitted < FACES_MAX_NEW; k++) {
            struct lm_box nb = landmark_box(f, &boxes[k]);
            if (!trk_is_new(&f->trk, &nb)) continue;
            fitted++;
            if (lm_fit_fixed(f->lm, avg->px, avg->w, avg->h, avg->stride, &nb, &s) == 0) {
                int slot = trk_add(&f->trk, &nb, &s, tdp);
                if (slot >= 0 && slot < TRK_MAX_FACES) found[slot] = boxes[k];
            }
        }
    }
    trk_end(&f->trk);
    out->t_ns = t_ns;
    out->n = 0;
    for (int i = 0; i < TRK_MAX_FACES; i++) {
        const struct trk_face *tf = &f->trk.face[i];
        if (tf->state == TRK_EMPTY) continue;
        struct faces_face *o = &out->face[out->n++];
        o->id = tf->id;
        o->state = tf->state;
        o->age = tf->age;
        o->box = tf->box;
        o->det = found[i];
        memcpy(o->pts, tf->smooth, sizeof o->pts);
        memcpy(o->pts_raw, tf->raw.q8, sizeof o->pts_raw);
        pose_of(f, depth, o);
    }
    return out->n;
}

int faces_still(struct faces *f, const struct avb_grey *luma, const struct avb_grey *avg,
                const struct avb_depth *depth, struct faces_out *out)
{
    int r = image_ok(f, luma, avg, depth);
    if (r) return r;
    struct det_box boxes[FACES_MAX_OUT];
    uint32_t budget = f->dp.window_budget;
    f->dp.window_budget = 0; /* one image, one chance: the whole sweep */
    det_reset_sweep(f->det);
    memset(&out->det, 0, sizeof out->det);
    int n = detect(f, luma, depth, boxes, FACES_MAX_OUT, out);
    f->dp.window_budget = budget;
    if (n < 0) return n;
    out->t_ns = 0;
    out->n = 0;
    for (int k = 0; k < n; k++) {
        struct faces_face *o = &out->face[out->n];
        struct lm_shape s;
        memset(o, 0, sizeof *o);
        o->box = landmark_box(f, &boxes[k]);
        if (lm_fit_fixed(f->lm, avg->px, avg->w, avg->h, avg->stride, &o->box, &s) != 0) continue;
        o->id = (uint32_t)out->n + 1;
        o->state = TRK_ACTIVE;
        o->det = boxes[k];
        memcpy(o->pts, s.q8, sizeof o->pts);
        memcpy(o->pts_raw, s.q8, sizeof o->pts_raw);
        pose_of(f, depth, o);
        out->n++;
    }
    return out->n;
}

uint32_t faces_reanchor_count(const struct faces *f) { return f->trk.reanchors; }
