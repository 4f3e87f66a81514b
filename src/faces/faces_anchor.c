/* SPDX-License-Identifier: Apache-2.0 */
/* faces_anchor.c — re-anchoring one track per frame against a fresh detection (faces.h). */
#include "faces/faces.h"

#define DLIB_PER_HAAR_Q16 60686 /* the dlib box is 0.926 of the Haar alt2 box (detect.h) */
#define MIN_IOU_PCT 30          /* a detection this far off an accepted track is not its face */

int faces_anchor_frame(const struct faces_anchor *a, const struct avb_grey *luma, const struct avb_grey *avg,
                       const struct avb_depth *depth, uint32_t fx_q4)
{
    int slot = trk_reanchor_due(a->trk);
    if (slot < 0) return 0;
    struct lm_box roi, tb;
    if (trk_search_box(a->trk, slot, &roi) || trk_box(a->trk, slot, &tb)) return 0;
    int32_t haar = (int32_t)(((int64_t)(tb.right - tb.left) << 16) / DLIB_PER_HAAR_Q16);
    struct det_params p = *a->dp;
    p.window_budget = 0; /* the region is small: one whole sweep */
    int recover = a->trk->face[slot].state == TRK_COASTING;
    /* a slid box may have shrunk or grown; an accepted track's box is its fit's, within a few
     * percent of the face: 0.8..1.25 (the small scales are most of a region's windows) */
    p.min_size = haar * (recover ? 60 : 80) / 100;
    p.max_size = haar * (recover ? 170 : 125) / 100;
    int rw = roi.right - roi.left + 1, rh = roi.bottom - roi.top + 1;
    p.fx_q4 = fx_q4;
    const int with_depth = avb_depth_present(depth);
    const struct avb_grey rg = { luma->px + (size_t)roi.top * (size_t)luma->stride + (size_t)roi.left, rw, rh, luma->stride };
    const struct avb_depth rd = {
        with_depth && a->depth_gating ? depth->mm + (size_t)roi.top * (size_t)depth->stride + (size_t)roi.left : NULL,
        rw, rh, with_depth ? depth->stride : rw };
    struct det_box boxes[8];
    struct det_stats st;
    const struct avb_depth *tdp = with_depth ? depth : NULL;
    int win_w, win_h;
    det_model_window(a->dm, &win_w, &win_h);
    if (p.min_size < win_w) p.min_size = win_w;
    if (p.max_size > rw) p.max_size = rw; /* a face filling the frame: the region is the image */
    if (p.max_size > rh) p.max_size = rh;
    int n = p.max_size >= p.min_size
                ? det_detect(a->det, &rg, &rd, &p, boxes, 8, &st)
                : 0;
    /* an accepted track: the detection on its box; a track that went bad this frame (its box may
     * have slid off the face): the detection nearest its box that no other track claims */
    const struct trk *t = a->trk;
    int best = -1;
    int64_t best_key = 0;
    struct lm_box bb = { 0, 0, 0, 0 };
    for (int k = 0; k < n; k++) {
        struct det_box d;
        boxes[k].x += roi.left;
        boxes[k].y += roi.top;
        det_box_to_dlib(a->dm, &boxes[k], &d);
        struct lm_box b = { d.x, d.y, d.x + d.w - 1, d.y + d.h - 1 };
        int iou = trk_iou_pct(&b, &tb), other = 0;
        for (int i = 0; i < TRK_MAX_FACES; i++)
            if (i != slot && t->face[i].id && trk_iou_pct(&b, &t->face[i].box) >= t->p.new_iou_pct) other = 1;
        if (other || (!recover && iou < MIN_IOU_PCT)) continue;
        int64_t dx = (b.left + b.right) - (tb.left + tb.right), dy = (b.top + b.bottom) - (tb.top + tb.bottom);
        int64_t key = recover ? dx * dx + dy * dy : -iou;
        if (best < 0 || key < best_key) { best = k; best_key = key; bb = b; }
    }
    if (best < 0) return trk_reanchor(a->trk, slot, NULL, NULL, tdp);
    struct lm_shape s;
    int r = lm_fit_fixed(a->lm, avg, &bb, &s);
    if (r) return r;
    return trk_reanchor(a->trk, slot, &bb, &s, tdp);
}
