/* SPDX-License-Identifier: Apache-2.0 */
/* track.h — multi-face tracking with stable ids, loss detection and one-euro landmark smoothing.
 *
 * Up to TRK_MAX_FACES faces (compile-time; params.max_faces is the runtime count). Each tracked
 * face's box for the next frame comes from its own landmarks, so the detector only has to find
 * NEW faces. One frame, on the processing thread:
 *
 *   trk_begin(&trk, t_ns);
 *   for (int i = 0; i < TRK_MAX_FACES; i++) {                       tracked faces: fit, then observe
 *       struct lm_box b; struct lm_shape s;
 *       if (trk_box(&trk, i, &b)) continue;
 *       if (!lm_fit_fixed(m, &grey, &b, &s)) trk_observe(&trk, i, &s, &depth);
 *   }
 *   k = trk_reanchor_due(&trk);                                     drift check / recovery, one track
 *   if (k >= 0) { trk_search_box(&trk, k, &roi); detect in roi, fit the best box -> s;
 *                 trk_reanchor(&trk, k, &det_box_or_NULL, &s, &depth); }     (faces_anchor.c)
 *   if (trk_detect_wanted(&trk)) {                                  new faces: budgeted detector
 *       n = det_detect(det, grey, ..., &dp, boxes, 16, &st);     (0 while a sweep is partial)
 *       for (k = 0; k < n; k++) {
 *           struct det_box d; det_box_to_dlib(det_model, &boxes[k], &d);
 *           struct lm_box b = { d.x, d.y, d.x + d.w - 1, d.y + d.h - 1 };
 *           if (trk_is_new(&trk, &b) && !lm_fit_fixed(m, &grey, &b, &s)) trk_add(&trk, &b, &s, &depth);
 *       }
 *   }
 *   trk_end(&trk);                 drops lost and duplicate tracks; trk.face[i] is the result
 *
 * Box rule (trk_box_from_shape): the bounding box of the 68 points, turned into the square dlib
 * box the landmark model expects using the mean shape's extent in box units (x 0.029446..0.970579,
 * y 0.162732..1.069708, docs/reference/dlib-model-format.md#what-the-real-file-holds): side = mean of the two extents
 * divided by 0.941133 and 0.906976, centre x = bbox centre, top = bbox y centre - 0.616220 side;
 * then shifted by the face's smoothed per-frame velocity: the mean of the last estimate and the
 * new per-frame move, restarted from 0 when the move goes against it (a reversal), halved on every
 * frame the track coasts (a bad fit's slide is not carried on).
 *
 * Quality (trk_observe; a frame failing one of these is "bad", the fit is not accepted, the box
 * coasts on its velocity, and after params.lost_frames consecutive bad frames the track is
 * dropped; a face found again later gets a new id unless re-identified, below):
 *   TRK_BAD_OUTSIDE  the box centre left the image;
 *   TRK_BAD_DRIFT    (the box jumped) the new box's side changed by more than max_scale_q16 or its centre moved
 *                    more than max_jump_q16 sides from the predicted box (the fit slid elsewhere);
 *   TRK_BAD_SHAPE    the shape, similarity-aligned to the last accepted one, differs by an RMS of
 *                    more than max_shape_q16 outer inter-ocular distances (36-45);
 *   TRK_BAD_DEPTH    with depth: no valid reading at the inner landmarks, a physical outer IOD
 *                    (px x median z / fx) outside iod_min_mm..iod_max_mm, or a depth jump of more
 *                    than max_dz_mm from the last accepted frame (an occluder or the background).
 *   A track whose slot is not observed in a frame counts that frame as bad. Optionally
 *   (confirm_frames > 0) a track that no detection overlapped for confirm_frames frames is
 *   dropped: without depth this is the only guard against a fit stuck on background.
 *   Two tracks accepted this frame whose boxes overlap by IoU > dup_iou_pct: the younger one is
 *   dropped (a coasting track over another face, e.g. hidden behind it, is left to recover).
 *
 * Drift and re-anchoring: the tracked landmarks can slide off the features while every check above
 * passes (each fit follows the box the last fit made). Every reanchor_frames accepted frames a
 * track's fit is compared with a fresh one from a detection around it: drift = mean distance of
 * the 68 points in outer IODs; above reanchor_q16 (0.08) the fresh fit replaces the track's (id,
 * velocity kept; smoothing restarted). A track whose fit was bad this frame is checked at once and,
 * if the fresh fit passes the outside/depth checks, recovered from it instead of coasting.
 *
 * Re-identification: a track dropped after lost_frames bad frames is remembered (TRK_LOST_MAX
 * entries: id, last accepted centre, box side, depth, time, appearance signature). A new face
 * started with a signature (trk_add_sig) and a remembered track with one are compared by
 * appearance, wherever the face is: the signature (trk_signature) is the grey image sampled in
 * the face's own frame (origin between the eye centres, axes along and across the eye line, unit
 * the eye-centre distance D): 8 x 8 cells from the brows to the chin and 4 x 2 cells of the
 * clothes below the neck, each region as z-scores (Q8; lighting gain and offset cancel), averaged
 * over the accepted frames (about 8), plus the physical outer IOD with depth. The id goes back when
 * the normalised correlation is at least reid_sig_q16 (0.80), the face was lost at most
 * reid_sig_ms ago (20 s) and (both with depth) the physical IODs agree within 15 %; among several,
 * the best correlation less 0.02 per box side of distance (so identical-looking people are told
 * apart by place). Otherwise the place rule: the nearest remembered track lost at most reid_ms
 * ago whose centre is within reid_dist_q16 box sides of the new one, whose side is within
 * max_scale_q16 and (both with depth) whose depth is within max_dz_mm, and, when both have
 * signatures, whose correlation is at least reid_place_sig_q16 (0.50: an expression or a turn
 * lowers it; a stranger at that place is a new person). The entry is used up. Tracks dropped unconfirmed or as duplicates are forgotten.
 *
 * Smoothing: a one-euro filter (Casiez, Roussel, Vogel, CHI 2012) per landmark coordinate in fixed
 * point: cutoff = min_cutoff + beta |dx/dt smoothed at d_cutoff|, alpha = r / (1 + r) with
 * r = 2 pi cutoff te (te from the frame timestamps). Defaults (pixels at 640x480, 30 Hz):
 * min_cutoff 0.5 Hz, beta 0.05 Hz per px/s, d_cutoff 1.0 Hz: stationary landmark noise is reduced
 * 3.3x while a 6 px step (an expression onset) is 50% through after 1 frame and 90% after 4
 * (tests/track checks these and a double reference; docs/track-pose.md has the trade-off table).
 * Raw (accepted) landmarks drive the boxes; the smoothed ones are for pose and AUs.
 *
 * No allocation: struct trk holds everything (about 8 KB per face slot); no stdio; not
 * thread-safe (one tracker per processing thread). Functions return 0 or a negative errno. */
#ifndef AVB_TRACK_H
#define AVB_TRACK_H
#include <stdint.h>
#include "core/fixed.h"
#include "core/view.h"
#include "landmarks/landmarks.h"

#define TRK_MAX_FACES 4
#define TRK_COORDS (2 * LM_POINTS)

enum { TRK_EMPTY = 0, TRK_ACTIVE = 1, TRK_COASTING = 2 };
enum { TRK_BAD_OUTSIDE = 1, TRK_BAD_DRIFT = 2, TRK_BAD_SHAPE = 4, TRK_BAD_DEPTH = 8, TRK_BAD_MISSED = 16 };

/* One-euro filter parameters, Q16: 0.5 Hz -> 32768, beta 0.05 (Hz per px/s) -> 3277. */
struct trk_euro_params { q16_t min_cutoff_q16, beta_q16, d_cutoff_q16; };
/* Per coordinate: filtered value in px Q16, filtered derivative in px/s Q16. */
struct trk_euro { int32_t x_q16, dx_q16; int primed; };

struct trk_params {
    int max_faces;            /* 1..TRK_MAX_FACES (runtime setting) */
    int lost_frames;          /* consecutive bad frames before a drop (5) */
    int confirm_frames;       /* 0 = off; else frames without an overlapping detection before a drop */
    int img_w, img_h;         /* image size (640, 480) */
    q16_t max_scale_q16;      /* box side ratio per frame (1.3 -> 85197) */
    q16_t max_jump_q16;       /* centre move from the prediction, in box sides (0.5) */
    q16_t max_shape_q16;      /* aligned RMS shape change in outer IODs (0.25) */
    int new_iou_pct;          /* a detection with IoU >= this vs a track (or centre inside it) is not new (25) */
    int dup_iou_pct;          /* two tracks above this IoU: the younger is dropped (50) */
    uint16_t iod_min_mm, iod_max_mm; /* physical outer eye-corner distance (60, 130) */
    uint16_t max_dz_mm;       /* depth jump per frame (150) */
    uint16_t z_min_mm, z_max_mm; /* valid depth readings (400, 4000) */
    int32_t fx_q8;            /* focal length, px Q8 (525 -> 134400) */
    struct trk_euro_params euro;
    int reanchor_frames;      /* check an accepted track against a fresh detection every N frames (10; 0 = off) */
    q16_t reanchor_q16;       /* re-anchor when the fresh fit differs by more than this mean point distance, IODs (0.08) */
    int reid_ms;              /* a lost track's id is given back to a face found within this time (2000; 0 = off) */
    q16_t reid_dist_q16;      /* ... whose centre is within this many box sides of where it was lost (1.5) */
    int reid_sig_ms;          /* ... or, by appearance, anywhere within this time (20000; 0 = signatures unused) */
    q16_t reid_sig_q16;       /* ... with a signature correlation of at least this (0.80 -> 52429) */
    q16_t reid_place_sig_q16; /* the place rule, both with signatures, needs at least this (0.50) */
};

/* Depth maps registered to the landmark image: struct avb_depth (core/view.h), mm, 0 = no reading. */

/* Appearance signature (re-identification, trk_sig.c): 72 cells, z-scores Q8 (1.0 -> 256, clipped
 * to +-4), TRK_SIG_NONE for cells of a region off the image or flat; n frames averaged (0 = none). */
#define TRK_SIG_CELLS 72
#define TRK_SIG_NONE INT16_MIN
struct trk_sig { int16_t v[TRK_SIG_CELLS]; int32_t iod_mm; int32_t n; };

struct trk_face {
    uint32_t id;              /* 1, 2, 3, ... never reused; 0 = empty slot */
    int state;                /* TRK_EMPTY / TRK_ACTIVE (accepted this frame) / TRK_COASTING */
    uint32_t age;             /* frames since the track started */
    uint32_t bad_frames;      /* consecutive bad frames */
    uint32_t since_confirm;   /* frames since a detection overlapped it */
    uint32_t last_bad;        /* TRK_BAD_* of the last bad frame */
    struct lm_box box;        /* the box to fit on the next frame */
    struct lm_shape raw;      /* last accepted fit */
    int32_t raw_side;         /* side of raw's box (px) */
    struct lm_px_q8 smooth[LM_POINTS]; /* one-euro filtered landmarks */
    int32_t z_mm;             /* median inner-landmark depth of the last accepted frame, 0 without */
    int32_t vel_q8[2];        /* smoothed box-centre velocity, px Q8 per frame */
    int32_t c_q8[2];          /* centre of the last accepted landmark box (before prediction), px Q8 */
    uint64_t t_ns;            /* timestamp of the last accepted frame */
    uint32_t since_anchor;    /* accepted frames since the landmarks were last checked against a detection */
    q16_t drift_q16;          /* last check: mean point distance of the tracked to the fresh fit, IODs (-1 none) */
    uint32_t reanchors;       /* times this track's landmarks were replaced by a fresh fit */
    int observed;             /* internal: observed in the current frame */
    struct trk_sig sig;       /* appearance, averaged over accepted frames (trk_sig_update) */
    struct trk_euro euro[TRK_COORDS];
};

#define TRK_LOST_MAX 8
/* A recently lost track (re-identification): where and when it was last accepted. */
struct trk_lost { uint32_t id; int32_t c_q8[2]; int32_t side; int32_t z_mm; uint64_t t_ns; struct trk_sig sig; };

struct trk {
    struct trk_params p;
    struct trk_face face[TRK_MAX_FACES];
    struct trk_lost lost[TRK_LOST_MAX];
    uint32_t reanchors;       /* re-anchors over all tracks */
    uint32_t reids;           /* ids given back by re-identification */
    uint32_t next_id;
    uint64_t t_ns;
    int in_frame;
};

void trk_params_default(struct trk_params *p);
/* -EINVAL for out-of-range parameters (logged with the field). */
int trk_init(struct trk *t, const struct trk_params *p);
/* Drops every track (a scene cut, a settings change); ids keep counting. */
void trk_reset(struct trk *t);

int trk_begin(struct trk *t, uint64_t t_ns);
/* 0 and the box to fit for an occupied slot, -ENOENT for an empty one. */
int trk_box(const struct trk *t, int slot, struct lm_box *box);
/* The fit of slot's box. 0 if accepted, 1 if the frame was bad (why: face[slot].last_bad). */
int trk_observe(struct trk *t, int slot, const struct lm_shape *s, const struct avb_depth *d);
/* 1 if the detector should run this frame (a free slot, or a track awaiting confirmation). */
int trk_detect_wanted(const struct trk *t);
/* 1 if the detection box is a new face; 0 if it overlaps a track (which counts as confirmation). */
int trk_is_new(struct trk *t, const struct lm_box *det);
/* Starts a track from a detection's box and its first fit: the slot index, -ENOSPC (max_faces
 * tracks already), -EBADMSG (the fit fails the depth/outside checks: not a face). */
int trk_add(struct trk *t, const struct lm_box *box, const struct lm_shape *s, const struct avb_depth *d);
/* trk_add with the new face's appearance signature (NULL: none), for re-identification by appearance. */
int trk_add_sig(struct trk *t, const struct lm_box *box, const struct lm_shape *s, const struct avb_depth *d,
                const struct trk_sig *sig);
/* An accepted track's signature of this frame, blended into its running one. */
void trk_sig_update(struct trk *t, int slot, const struct trk_sig *sig);
/* The signature of the face with landmarks pts in grey g (the landmark grey); d (optional, with
 * fx_q8 the focal length, px Q8) gives the physical IOD. 0, or -1 (eyes off the image, too close
 * together, or a flat face region): out->n = 0. Work: 648 pixel reads, a sort of <= 51 depths. */
int trk_signature(const struct avb_grey *g, const struct lm_px_q8 *pts, const struct avb_depth *d, int32_t fx_q8,
                  struct trk_sig *out);
/* Normalised correlation of two signatures over the cells both hold, Q16 (1.0 -> 65536); 0 when
 * either has none. */
q16_t trk_sig_similarity(const struct trk_sig *a, const struct trk_sig *b);
/* acc := running mean of acc and s (a plain copy when acc has none). */
void trk_sig_blend(struct trk_sig *acc, const struct trk_sig *s);
/* Ends the frame: unobserved slots count a bad frame, lost/unconfirmed/duplicate tracks are
 * dropped. Returns the number of occupied slots. */
int trk_end(struct trk *t);
int trk_count(const struct trk *t);

/* Re-anchoring (between the observe loop and trk_end). The slot whose landmarks are due for a
 * check against a fresh detection, one per frame, or -1: a track whose fit was bad this frame
 * (recovery: its fit slid off the face), else the accepted track longest unchecked for at least
 * reanchor_frames frames. */
int trk_reanchor_due(const struct trk *t);
/* The region to search for slot's face: its box grown by half a side on every side (one side for a
 * track that was bad this frame), clipped to the image (inclusive corners). */
int trk_search_box(const struct trk *t, int slot, struct lm_box *roi);
/* The check: det = the detection on the track (NULL: none found, checked again in half the
 * interval), fresh = the landmark fit from det's box. drift = mean distance of the track's
 * accepted points to fresh's, in fresh's outer IODs; above reanchor_q16 (or always, for a track
 * that was bad this frame, if fresh passes its depth-jump check) the track takes the fresh fit
 * (box, landmarks, smoothing restarted, accepted this frame; the id stays). 1 re-anchored, 0 consistent,
 * -EINVAL, -ENOENT (empty slot), -EBADMSG (fresh fails the depth/outside checks: kept as is). */
int trk_reanchor(struct trk *t, int slot, const struct lm_box *det, const struct lm_shape *fresh, const struct avb_depth *d);

/* The box rule above without the velocity term. */
void trk_box_from_shape(const struct lm_px_q8 *pts, struct lm_box *box);
/* IoU of two inclusive boxes in percent (0..100). */
int trk_iou_pct(const struct lm_box *a, const struct lm_box *b);

/* One-euro filter step: x in px Q16, te in seconds Q16 (1/30 s -> 2185); returns the filtered value. */
int32_t trk_euro_step(struct trk_euro *f, const struct trk_euro_params *p, int32_t x_q16, q16_t te_q16);
#endif
