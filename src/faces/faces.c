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
/* Depth proposals (Kinect): the Haar box is about 1.1 face widths (alt2 box 44 px at 2030 mm on
 * the four-person scene, 150 mm face -> 38.8 px) */
#define BOX_PER_FACE_Q8 282
#define PROP_SCANS 2            /* proposal regions searched per frame */
#define PROP_WIDE_AFTER 1       /* failed searches of a proposal before its wide scale range */
#define PROP_FALLBACK_AFTER 3   /* ... before budgeted full-frame slices help find it */
#define PROP_FORGET_FRAMES 30   /* a remembered proposal not seen for this long is forgotten */
#define FALLBACK_HOLD_FRAMES 90 /* after a fallback sweep that found nothing: none for 3 s */
#define RGB_PERIOD_NS 333333333ull /* without depth: a new face is found within a third of a second */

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
    /* depth proposals (Kinect) */
    struct det_prop *prop;
    struct det_prop_params ppar;
    struct faces_prop_mem mem[FACES_PROP_MEM];
    uint32_t frame_no, prop_rr, fallback_hold;
    uint32_t prop_clear_frame;    /* the last search whose every proposal lay on a track (0: none) */
    int prop_clear_tracks, prop_clear_n; /* ... the tracks then and its proposals */
    /* detection schedule without depth */
    uint64_t last_t_ns, last_det_ns;
    int det_ran;
    uint32_t sweep_acc, sweep_windows;  /* windows of the running and of the last whole Haar sweep */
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
             (size_t)((w + DET_BLOCK - 1) / DET_BLOCK) * (size_t)((h + DET_BLOCK - 1) / DET_BLOCK) * 8 + (2u << 20);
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
    if ((r = det_propose_init(a, w, h, &f->prop)) != 0) return r;
    det_prop_params_default(&f->ppar);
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
    f->ppar.fx_q4 = f->dp.fx_q4;
    *out = f;
    return 0;
}

void faces_reset(struct faces *f)
{
    trk_reset(&f->trk);
    det_reset_sweep(f->det);
    memset(f->mem, 0, sizeof f->mem);
    f->det_ran = 0; /* the next frame is searched */
    f->sweep_acc = 0;
    f->fallback_hold = 0;
    f->prop_clear_frame = 0;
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

/* New detections as tracks: at most FACES_MAX_NEW fits per frame over all calls (*fitted). Returns
 * the number of tracks started; *known = 1 when a box lay on a tracked face. */
static int add_new(struct faces *f, const struct avb_grey *avg, const struct avb_depth *tdp, const struct det_box *boxes,
                   int n, int *fitted, struct det_box *found, int *known)
{
    int added = 0;
    struct lm_shape s;
    for (int k = 0; k < n && *fitted < FACES_MAX_NEW; k++) {
        struct lm_box nb = landmark_box(f, &boxes[k]);
        if (!trk_is_new(&f->trk, &nb)) { if (known) *known = 1; continue; }
        (*fitted)++;
        if (lm_fit_fixed(f->lm, avg, &nb, &s) == 0) {
            struct trk_sig sg;
            trk_signature(avg, s.q8, tdp, f->cam.fx_q8, &sg); /* n = 0 when none: the place rule */
            int slot = trk_add_sig(&f->trk, &nb, &s, tdp, &sg);
            if (slot >= 0 && slot < TRK_MAX_FACES) { found[slot] = boxes[k]; added++; }
        }
    }
    return added;
}

static void stats_add(struct det_stats *acc, const struct det_stats *st)
{
    acc->windows += st->windows;
    acc->windows_gated += st->windows_gated;
    acc->scales += st->scales;
    acc->scales_gated += st->scales_gated;
    acc->candidates += st->candidates;
    acc->dropped += st->dropped;
    acc->rejected_depth += st->rejected_depth;
}

static int32_t prop_box_side(const struct det_proposal *pr) { return (int32_t)(((int64_t)pr->face_px * BOX_PER_FACE_Q8 + 128) >> 8); }

void faces_proposal_region(const struct det_proposal *pr, int w, int h, struct lm_box *roi, int32_t *box_side)
{
    int32_t e = prop_box_side(pr);
    int32_t hw = e * 85 / 100, x0 = pr->cx - hw, x1 = pr->cx + hw, y0 = pr->top - e / 10, y1 = pr->top + e * 16 / 10;
    roi->left = x0 < 0 ? 0 : x0;
    roi->top = y0 < 0 ? 0 : y0;
    roi->right = x1 > w - 1 ? w - 1 : x1;
    roi->bottom = y1 > h - 1 ? h - 1 : y1;
    if (box_side) *box_side = e;
}

/* A proposal on a tracked face: its expected box centre inside a track's box grown by a quarter side. */
static int prop_tracked(const struct faces *f, const struct det_proposal *pr)
{
    int32_t e = prop_box_side(pr), cx = pr->cx, cy = pr->top + e * 8 / 10;
    for (int i = 0; i < TRK_MAX_FACES; i++) {
        const struct trk_face *t = &f->trk.face[i];
        if (!t->id) continue;
        int32_t m = (t->box.right - t->box.left) / 4;
        if (cx >= t->box.left - m && cx <= t->box.right + m && cy >= t->box.top - m && cy <= t->box.bottom + m) return 1;
    }
    return 0;
}

/* The remembered entry of a proposal (same place and size within half a face), made when new. */
static struct faces_prop_mem *prop_mem(struct faces *f, const struct det_proposal *pr)
{
    struct faces_prop_mem *old = &f->mem[0];
    for (int i = 0; i < FACES_PROP_MEM; i++) {
        struct faces_prop_mem *e = &f->mem[i];
        if (e->face_px && f->frame_no - e->seen > PROP_FORGET_FRAMES) e->face_px = 0;
        int32_t tol = pr->face_px / 2;
        if (e->face_px && abs(e->cx - pr->cx) <= tol && abs(e->top - pr->top) <= tol && e->face_px * 13 >= pr->face_px * 10 &&
            pr->face_px * 13 >= e->face_px * 10) {
            e->cx = pr->cx;
            e->top = pr->top;
            e->face_px = pr->face_px;
            e->seen = f->frame_no;
            return e;
        }
        if (!e->face_px || (old->face_px && e->seen < old->seen)) old = e;
    }
    *old = (struct faces_prop_mem){ pr->cx, pr->top, pr->face_px, 0, f->frame_no };
    return old;
}

/* The Haar detector on one proposal's region (faces_proposal_region: 1.7 expected box sides wide
 * around cx, from 0.1 above the head top down 1.6; on the synthetic scenes the box's top is 0.3
 * below the head top, its centre within 0.2 of cx); box sides 0.92..1.08 of the expected one, one
 * or two levels of the 1.1 pyramid (wide: 0.7..1.5). */
static int scan_proposal(struct faces *f, const struct avb_grey *luma, const struct avb_depth *tdp,
                         const struct det_proposal *pr, int wide, struct det_box *boxes, int max, struct det_stats *st)
{
    int32_t e;
    struct lm_box roi;
    faces_proposal_region(pr, luma->w, luma->h, &roi, &e);
    int x0 = roi.left, x1 = roi.right, y0 = roi.top, y1 = roi.bottom;
    int rw = x1 - x0 + 1, rh = y1 - y0 + 1, win_w, win_h;
    det_model_window(f->dm, &win_w, &win_h);
    struct det_params p = f->dp;
    p.window_budget = 0;
    p.min_size = wide ? e * 70 / 100 : e * 92 / 100;
    p.max_size = wide ? e * 150 / 100 : e * 108 / 100;
    if (p.min_size < win_w) p.min_size = win_w;
    if (p.max_size > rw) p.max_size = rw;
    if (p.max_size > rh) p.max_size = rh;
    memset(st, 0, sizeof *st);
    if (p.max_size < p.min_size || rw < win_w || rh < win_h) return 0;
    const struct avb_grey rg = { luma->px + (size_t)y0 * (size_t)luma->stride + (size_t)x0, rw, rh, luma->stride };
    const struct avb_depth rd = { tdp->mm + (size_t)y0 * (size_t)tdp->stride + (size_t)x0, rw, rh, tdp->stride };
    int n = det_detect(f->det_roi, &rg, &rd, &p, boxes, max, st);
    for (int k = 0; k < n; k++) {
        boxes[k].x += x0;
        boxes[k].y += y0;
    }
    return n;
}

int faces_proposals(struct faces *f, const struct avb_depth *depth, struct det_proposal *out, int max_out)
{
    return det_propose(f->prop, depth, &f->ppar, out, max_out, NULL);
}

int faces_scan_proposal(struct faces *f, const struct avb_grey *luma, const struct avb_depth *depth,
                        const struct det_proposal *pr, int wide, struct det_box *boxes, int max, struct det_stats *st)
{
    if (!luma || !luma->px || !avb_depth_present(depth) || depth->w != luma->w || depth->h != luma->h || luma->w > f->w ||
        luma->h > f->h)
        return -EINVAL;
    return scan_proposal(f, luma, depth, pr, wide, boxes, max, st);
}

/* Kinect: new faces from the depth proposals not on a tracked face, PROP_SCANS per frame in turn;
 * the budgeted full-frame sweep only while a proposal stays unexplained (PROP_FALLBACK_AFTER). */
static void detect_proposals(struct faces *f, const struct avb_grey *luma, const struct avb_grey *avg,
                             const struct avb_depth *depth, const struct avb_depth *tdp, struct det_box *found,
                             struct faces_out *out)
{
    struct det_proposal props[DET_MAX_PROPOSALS];
    struct det_prop_stats ps;
    int np = det_propose(f->prop, tdp, &f->ppar, props, DET_MAX_PROPOSALS, &ps);
    out->proposals = np < 0 ? 0 : np;
    int idx[DET_MAX_PROPOSALS], nu = 0;
    for (int k = 0; k < np; k++)
        if (!prop_tracked(f, &props[k])) idx[nu++] = k;
    out->proposals_new = nu;
    f->prop_clear_frame = nu == 0 ? f->frame_no : 0;
    f->prop_clear_tracks = trk_count(&f->trk);
    f->prop_clear_n = out->proposals;
    int fitted = 0, fallback = 0;
    struct det_box boxes[16];
    for (int j = 0; j < nu; j++) {
        const struct det_proposal *pr = &props[idx[(j + (int)f->prop_rr) % nu]];
        struct faces_prop_mem *e = prop_mem(f, pr);
        if (out->proposals_scanned >= PROP_SCANS) {
            fallback |= e->fails >= PROP_FALLBACK_AFTER;
            continue;
        }
        struct det_stats st;
        int n = scan_proposal(f, luma, tdp, pr, e->fails >= PROP_WIDE_AFTER, boxes, 16, &st);
        out->proposals_scanned++;
        out->detected = 1;
        stats_add(&out->det, &st);
        int known = 0;
        if (add_new(f, avg, tdp, boxes, n, &fitted, found, &known) > 0 || known) e->fails = 0;
        else e->fails++;
        fallback |= e->fails >= PROP_FALLBACK_AFTER;
    }
    f->prop_rr++;
    if (!fallback || f->frame_no < f->fallback_hold) return;
    f->prop_clear_frame = 0;
    struct det_stats st;
    int n = det_detect(f->det, luma, depth, &f->dp, boxes, 16, &st);
    out->full_slice = 1;
    out->detected = 1;
    stats_add(&out->det, &st);
    out->det.sweep_done = st.sweep_done;
    if (n >= 0 && add_new(f, avg, tdp, boxes, n, &fitted, found, NULL) == 0 && st.sweep_done)
        f->fallback_hold = f->frame_no + FALLBACK_HOLD_FRAMES;
}

/* The frame after a search whose every proposal lay on a track, with the same tracks: the search
 * is skipped once (at most every other frame; a person entering is searched for a frame later). */
static int prop_skip(const struct faces *f)
{
    return f->prop_clear_frame && f->prop_clear_frame + 1 == f->frame_no && trk_count(&f->trk) == f->prop_clear_tracks;
}

/* Without depth proposals: the detector on a schedule. HOG (a whole pyramid per call) runs when
 * the next frame would be more than RGB_PERIOD_NS after its last run; the budgeted Haar sweep gets
 * at least the windows per frame that complete a sweep within RGB_PERIOD_NS (from the size of the
 * last whole sweep). A budget of 0 (one image, one chance) searches every frame whole. */
static void detect_scheduled(struct faces *f, const struct avb_grey *luma, const struct avb_grey *avg,
                             const struct avb_depth *depth, const struct avb_depth *tdp, uint64_t t_ns,
                             struct det_box *found, struct faces_out *out)
{
    uint64_t dt = f->last_t_ns && t_ns > f->last_t_ns && t_ns - f->last_t_ns < 1000000000ull ? t_ns - f->last_t_ns : 33333333ull;
    if (dt > RGB_PERIOD_NS / 2) dt = RGB_PERIOD_NS / 2;
    uint32_t budget = f->dp.window_budget;
    if (f->hog && budget && f->det_ran && t_ns >= f->last_det_ns && t_ns - f->last_det_ns + dt <= RGB_PERIOD_NS) return;
    if (!f->hog && budget && !tdp && f->sweep_windows) {
        uint64_t need = ((uint64_t)f->sweep_windows * dt + (RGB_PERIOD_NS - dt) - 1) / (RGB_PERIOD_NS - dt);
        if (need > budget) f->dp.window_budget = need > UINT32_MAX ? UINT32_MAX : (uint32_t)need;
    }
    struct det_box boxes[16];
    int n = detect(f, luma, depth, boxes, 16, out);
    f->dp.window_budget = budget;
    f->det_ran = 1;
    f->last_det_ns = t_ns;
    if (!f->hog) {
        f->sweep_acc += out->det.windows;
        if (out->det.sweep_done) { f->sweep_windows = f->sweep_acc; f->sweep_acc = 0; }
    }
    out->full_slice = 1;
    int fitted = 0;
    if (n > 0) add_new(f, avg, tdp, boxes, n, &fitted, found, NULL);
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
    f->frame_no++;
    for (int i = 0; i < TRK_MAX_FACES; i++) {
        if (trk_box(&f->trk, i, &b)) continue;
        if (lm_fit_fixed(f->lm, avg, &b, &s) == 0) trk_observe(&f->trk, i, &s, tdp);
    }
    struct faces_anchor fa = { &f->trk, f->det_roi, f->dm, &f->dp, f->lm, f->s.depth_gating };
    faces_anchor_frame(&fa, luma, avg, &td, (uint32_t)(f->cam.fx_q8 >> 4));
    memset(&out->det, 0, sizeof out->det);
    out->detected = 0;
    out->proposals = -1;
    out->proposals_new = out->proposals_scanned = out->full_slice = 0;
    if (trk_detect_wanted(&f->trk)) {
        if (tdp && !f->hog && f->s.depth_gating && f->dp.window_budget) {
            if (prop_skip(f)) out->proposals = f->prop_clear_n;
            else detect_proposals(f, luma, avg, depth, tdp, found, out);
        } else detect_scheduled(f, luma, avg, depth, tdp, t_ns, found, out);
    }
    f->last_t_ns = t_ns;
    trk_end(&f->trk);
    for (int i = 0; i < TRK_MAX_FACES; i++) { /* appearance of every accepted face, for re-identification */
        const struct trk_face *tf = &f->trk.face[i];
        struct trk_sig sg;
        if (tf->id && tf->state == TRK_ACTIVE && tf->age > 0 && trk_signature(avg, tf->raw.q8, tdp, f->cam.fx_q8, &sg) == 0)
            trk_sig_update(&f->trk, i, &sg);
    }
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
        if (lm_fit_fixed(f->lm, avg, &o->box, &s) != 0) continue;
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
uint32_t faces_reid_count(const struct faces *f) { return f->trk.reids; }
