/* SPDX-License-Identifier: Apache-2.0 */
/* faces.h — the face stages of the loop, wired in order for one frame: track the known faces
 * (landmarks on each track's predicted box), look for new ones, smooth, lift to 3D and estimate
 * each head's pose. New faces: with depth (the Haar path) only in the regions of the depth
 * proposals not on a tracked face (detect/det_propose.h; at most two regions per frame at one or
 * two scales; the budgeted full-frame sweep only for a proposal three searches did not explain;
 * after a search whose every proposal lay on a track the next frame, with the same tracks, skips
 * it: a person entering is found a frame later at most);
 * without depth on a schedule that finds a new face within a third of a second.
 *
 *   size_t need; faces_arena_bytes(&settings.faces, 640, 480, &need);            (sizing)
 *   struct faces *f; faces_open(&settings.faces, arena, 640, 480, &f);             (init)
 *   faces_frame(f, &luma, &avg, &depth, t_ns, &out);                              (per frame)
 *   faces_still(f, &luma, &avg, &depth, &out);                                    (one photograph)
 *
 * Inputs (views, src/core/view.h): the detector's grey (BT.601 luma, what the cascade was trained
 * on), the landmark model's grey ((R+G+B)/3, dlib's), both at most the size given at open, and
 * optionally the depth in mm registered onto that image (NULL or a NULL view = none): with it the
 * detector is depth-gated, the tracker checks physical size and depth jumps, and the pose is the
 * weighted 3D Kabsch fit with occlusion; without it the detector searches fully and the pose comes
 * from PnP. faces_frame tracks across frames (video); faces_still treats the image on its own: a
 * whole detector sweep, every detection fitted (up to FACES_MAX_OUT), no tracker, no smoothing.
 * Output: struct faces_out, a plain struct of up to TRK_MAX_FACES faces (copyable into a triple
 * buffer for the outputs). Work per frame: at most max_faces landmark fits for tracks, plus the
 * detector's budget and at most FACES_MAX_NEW fits of new detections, plus one re-anchoring check
 * (a detector sweep on a region around one track and a fit) every few frames; no allocation after init.
 * Detector (faces.detector): hog = dlib's HOG detector, fixed path (faces from ~80 px, or ~40 px
 * with faces.hog_upsample = 1), a whole pyramid per detection frame, its box used directly as the
 * landmark box (the model was trained on those boxes), no depth gating; haar = the depth-gated,
 * budgeted cascade, its box mapped by det_box_to_dlib; auto (default) = hog for photographs and
 * video files, haar for the Kinect loop (which needs the per-frame budget and depth gating): the
 * caller resolves it with faces_settings_resolve.
 * Models: the stage owns their names: FACES_LM_MODEL and FACES_DET_MODEL in the faces.models
 * folder (made by `make` under build/models), and faces_model_path() for tools that want the
 * optional float reference model. Memory: everything from the arena given to faces_open;
 * faces_arena_bytes() says how much (it reads the landmark model's header). */
#ifndef AVB_FACES_H
#define AVB_FACES_H
#include <stdbool.h>
#include <stdint.h>
#include "core/arena.h"
#include "core/config.h"
#include "core/view.h"
#include "detect/det_propose.h"
#include "detect/detect.h"
#include "detect/hog.h"
#include "landmarks/landmarks.h"
#include "pose/pose.h"
#include "track/track.h"

#define FACES_MAX_NEW 4        /* new detections fitted per frame at most */
#define FACES_MAX_OUT 64       /* faces in one result: TRK_MAX_FACES tracked, or a photograph's */
#define FACES_LM_MODEL "lm68.bin"          /* 68-point ERT, fixed-point layout (landmarks/) */
#define FACES_LM_REF_MODEL "lm68_ref.bin"  /* the same model in dlib's float layout (optional) */
#define FACES_DET_MODEL "face_cascade.bin" /* the face cascade (detect/) */
#define FACES_HOG_MODEL "face_hog.bin"     /* dlib's HOG frontal face detector (detect/hog.h) */
#define FACES_MODELS_MAX 200

/* [faces] of config/avatarbox.conf */
struct faces_settings {
    bool enabled;
    int max_faces;             /* 1..TRK_MAX_FACES */
    int detect_budget;         /* detector windows per frame; 0 = a whole sweep per frame */
    bool depth_gating;
    char models[FACES_MODELS_MAX];
    int detector;              /* FACES_DET_AUTO, FACES_DET_HOG, FACES_DET_HAAR */
    int hog_upsample;          /* HOG: pyramid levels above the image (0 or 1) */
    int reanchor_frames;       /* landmarks checked against a fresh detection every N frames (0 = never) */
    int reid_ms;               /* a lost face found again within this time gets its id back (0 = never) */
};
enum { FACES_DET_AUTO, FACES_DET_HOG, FACES_DET_HAAR };
/* auto -> hog for photographs and video files (kinect = 0), haar for the Kinect loop. */
void faces_settings_resolve(struct faces_settings *s, int kinect);
extern const struct avb_cfg_key faces_cfg_keys[];

struct faces_face {
    uint32_t id;               /* stable while tracked; never reused (faces_still: 1..n) */
    int state;                 /* TRK_ACTIVE (fitted this frame) or TRK_COASTING */
    uint32_t age;
    struct lm_box box;         /* the box the landmarks were fitted in (dlib convention) */
    struct det_box det;    /* the detection that found the face this frame (w = 0: none) */
    struct lm_px_q8 pts[LM_POINTS];   /* one-euro smoothed landmarks, pixel Q8 (faces_still: raw) */
    struct lm_px_q8 pts_raw[LM_POINTS]; /* the last accepted fit, unsmoothed, pixel Q8 (a coasting track:
                                         * its last accepted fit); for stages that filter themselves (au) */
    int pose_ok;
    struct pose_result pose;
};
struct faces_out {
    uint64_t t_ns;
    int n;
    struct faces_face face[FACES_MAX_OUT];
    struct det_stats det;  /* the detector's work in this frame (proposal regions and full-frame slice summed) */
    int detected;              /* the detector ran this frame */
    int proposals;             /* depth proposals this frame (heads; -1: not used: no depth or not the Haar path) */
    int proposals_new;         /* ... of them not on a tracked face */
    int proposals_scanned;     /* ... of them searched this frame */
    int full_slice;            /* a full-frame (budgeted) detector slice ran this frame */
};

/* A proposal searched without a face found, remembered across frames: after PROP_WIDE_AFTER
 * failures it is searched over the whole face size range, after PROP_FALLBACK_AFTER the budgeted
 * full-frame sweep helps (faces.c). */
#define FACES_PROP_MEM 8
struct faces_prop_mem { int32_t cx, top, face_px; uint32_t fails, seen; };

struct faces;
/* Arena bytes faces_open needs for images up to w x h with these settings (reads the landmark
 * model's header: -ENOENT etc. when it is missing, logged with the path). */
int faces_arena_bytes(const struct faces_settings *s, int w, int h, size_t *bytes);
/* Loads the models and carves the detector, tracker and pose state for images up to w x h. */
int faces_open(const struct faces_settings *s, struct avb_arena *a, int w, int h, struct faces **out);
/* path of model `name` (one of the FACES_*_MODEL names) in the settings' folder. */
int faces_model_path(const struct faces_settings *s, const char *name, char *buf, size_t len);
/* Drops every track (a scene cut: the next image is unrelated to the last). */
void faces_reset(struct faces *f);
/* Detector windows per frame from now on (0 = a whole sweep per frame: single images). */
void faces_set_detect_budget(struct faces *f, uint32_t windows);
/* Detector window side limits for photographs (px; 0 = the model's own). */
void faces_set_min_size(struct faces *f, int px);
/* One video frame: returns the number of faces in out (0..max_faces) or -errno. */
int faces_frame(struct faces *f, const struct avb_grey *luma, const struct avb_grey *avg,
                const struct avb_depth *depth, uint64_t t_ns, struct faces_out *out);
/* One photograph, on its own: returns the number of faces in out (0..FACES_MAX_OUT) or -errno. */
int faces_still(struct faces *f, const struct avb_grey *luma, const struct avb_grey *avg,
                const struct avb_depth *depth, struct faces_out *out);
/* The region a depth proposal is searched in (inclusive corners, clipped to w x h) and the expected
 * detector box side there (about 1.1 face widths: *box_side). */
void faces_proposal_region(const struct det_proposal *pr, int w, int h, struct lm_box *roi, int32_t *box_side);
/* The proposal search of faces_frame, step by step (benchmarks, tests): the depth proposals of a
 * frame (det_propose with the stage's camera) and the detector on one proposal's region (wide:
 * its whole face size range); boxes in image pixels. Return counts or -errno. */
int faces_proposals(struct faces *f, const struct avb_depth *depth, struct det_proposal *out, int max_out);
int faces_scan_proposal(struct faces *f, const struct avb_grey *luma, const struct avb_depth *depth,
                        const struct det_proposal *pr, int wide, struct det_box *boxes, int max, struct det_stats *st);
/* Re-anchors so far (a track's landmarks replaced by a fresh detection's fit; track.h). */
uint32_t faces_reanchor_count(const struct faces *f);
/* Ids given back by re-identification so far (track.h). */
uint32_t faces_reid_count(const struct faces *f);

/* Re-anchoring, one track per frame (faces_anchor.c): the Haar detector on a small region around
 * the track that is due (trk_reanchor_due), the landmark fit from the best detection, trk_reanchor.
 * Work: one detector sweep over about (2 box sides)^2 at 0.8..1.25x the track's scale (a coasting
 * track's recovery: 0.6..1.7x), one fit. */
struct faces_anchor {
    struct trk *trk;
    struct det *det;                /* a detector of its own (the main one keeps its sweep) */
    const struct det_model *dm;
    const struct det_params *dp;
    const struct lm_model *lm;
    bool depth_gating;                  /* the region's detector is depth-gated (with depth) */
};
/* luma: the detector's grey, avg: the landmarks' grey (same size); depth: registered mm or absent. */
int faces_anchor_frame(const struct faces_anchor *a, const struct avb_grey *luma, const struct avb_grey *avg,
                       const struct avb_depth *depth, uint32_t fx_q4);
#endif
