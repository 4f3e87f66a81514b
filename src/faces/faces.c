#include "faces/faces.h"
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include "core/log.h"

struct faces {
    struct faces_settings s;
    int w, h;
    struct lm_model *lm;
    struct avb_det_model *dm;
    struct avb_det *det;
    struct avb_det_params dp;
    struct avb_det *det_roi;          /* re-anchoring's own detector */
    struct trk trk;
    struct pose_params pp;
    struct pose_camera cam;
};

int faces_init(struct faces **out, const struct faces_settings *s, struct avb_arena *a, int w, int h)
{
    struct faces *f = AVB_ARENA_NEW(a, struct faces, 1, "faces");
    if (!f) return -ENOMEM;
    f->s = *s;
    f->w = w;
    f->h = h;
    char path[FACES_MODELS_MAX + 32];
    snprintf(path, sizeof path, "%s/lm68.bin", s->models);
    int r = lm_model_load(path, a, &f->lm);
    if (r) return r;
    snprintf(path, sizeof path, "%s/face_cascade.bin", s->models);
    if ((r = avb_det_model_load_file(&f->dm, path, a)) != 0) return r;
    if ((r = avb_det_init(&f->det, f->dm, a, w, h)) != 0) return r;
    if ((r = avb_det_init(&f->det_roi, f->dm, a, w, h)) != 0) return r;
    avb_det_params_default(&f->dp, f->dm);
    f->dp.window_budget = (uint32_t)s->detect_budget;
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
    *out = f;
    return 0;
}

void faces_reset(struct faces *f)
{
    trk_reset(&f->trk);
    avb_det_reset_sweep(f->det);
}

void faces_set_detect_budget(struct faces *f, uint32_t windows) { f->dp.window_budget = windows; }

int faces_frame(struct faces *f, const uint8_t *luma, const uint8_t *avg, const uint16_t *reg_mm,
                uint64_t t_ns, struct faces_out *out)
{
    struct trk_depth td = { reg_mm, f->w, f->h, f->w };
    const struct trk_depth *tdp = reg_mm ? &td : NULL;
    struct lm_shape s;
    struct lm_box b;
    int r = trk_begin(&f->trk, t_ns);
    if (r) return r;
    for (int i = 0; i < TRK_MAX_FACES; i++) {
        if (trk_box(&f->trk, i, &b)) continue;
        if (lm_fit_fixed(f->lm, avg, f->w, f->h, f->w, &b, &s) == 0) trk_observe(&f->trk, i, &s, tdp);
    }
    struct faces_anchor fa = { &f->trk, f->det_roi, f->dm, &f->dp, f->lm, f->w, f->h, f->s.depth_gating };
    faces_anchor_frame(&fa, luma, avg, reg_mm, (uint32_t)(f->cam.fx_q8 >> 4));
    memset(&out->det, 0, sizeof out->det);
    out->detected = 0;
    if (trk_detect_wanted(&f->trk)) {
        struct avb_det_box boxes[16];
        struct avb_det_depth dd = { reg_mm, f->w, (uint32_t)(f->cam.fx_q8 >> 4) };
        int n = avb_det_detect(f->det, luma, f->w, f->h, f->w, reg_mm && f->s.depth_gating ? &dd : NULL, &f->dp,
                               boxes, 16, &out->det);
        out->detected = 1;
        for (int k = 0, fitted = 0; k < n && fitted < FACES_MAX_NEW; k++) {
            struct avb_det_box d;
            avb_det_box_to_dlib(f->dm, &boxes[k], &d);
            struct lm_box nb = { d.x, d.y, d.x + d.w - 1, d.y + d.h - 1 };
            if (!trk_is_new(&f->trk, &nb)) continue;
            fitted++;
            if (lm_fit_fixed(f->lm, avg, f->w, f->h, f->w, &nb, &s) == 0) trk_add(&f->trk, &nb, &s, tdp);
        }
    }
    trk_end(&f->trk);
    out->t_ns = t_ns;
    out->n = 0;
    struct pose_depth pd = { reg_mm, f->w, f->h, f->w };
    for (int i = 0; i < TRK_MAX_FACES; i++) {
        const struct trk_face *tf = &f->trk.face[i];
        if (tf->state == TRK_EMPTY) continue;
        struct faces_face *o = &out->face[out->n++];
        o->id = tf->id;
        o->state = tf->state;
        o->age = tf->age;
        o->box = tf->box;
        memcpy(o->pts, tf->smooth, sizeof o->pts);
        o->pose_ok = pose_estimate(&pose_canon68, &f->pp, &f->cam, o->pts, reg_mm ? &pd : NULL, &o->pose) == 0;
    }
    return out->n;
}

uint32_t faces_reanchor_count(const struct faces *f) { return f->trk.reanchors; }
