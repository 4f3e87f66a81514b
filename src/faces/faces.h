/* faces.h — the face stages of the loop, wired in order for one frame: track the known faces
 * (landmarks on each track's predicted box), look for new ones with the depth-gated detector
 * within a per-frame window budget, smooth, lift to 3D and estimate each head's pose.
 *
 *   struct faces *f; faces_init(&f, &settings.faces, arena, 640, 480);           (init)
 *   faces_frame(f, grey_luma, grey_avg, reg_mm_or_NULL, t_ns, &out);             (per frame)
 *
 * Inputs: the detector's grey (BT.601 luma, what the cascade was trained on), the landmark
 * model's grey ((R+G+B)/3, dlib's), both w x h with stride w, and optionally the depth in mm
 * registered onto that image (0 = none): with it the detector is depth-gated, the tracker checks
 * physical size and depth jumps, and the pose is the weighted 3D Kabsch fit with occlusion; without
 * it the detector searches fully and the pose comes from PnP.
 * Output: struct faces_out, a plain struct of up to TRK_MAX_FACES faces (copyable into a triple
 * buffer for the outputs). Work per frame: at most max_faces landmark fits for tracks, plus the
 * detector's budget and at most FACES_MAX_NEW fits of new detections, plus one re-anchoring check
 * (a detector sweep on a region around one track and a fit) every few frames; no allocation after init.
 * Models: build/models/lm68.bin and build/models/face_cascade.bin (faces.models folder). */
#ifndef AVB_FACES_H
#define AVB_FACES_H
#include <stdbool.h>
#include <stdint.h>
#include "core/arena.h"
#include "core/config.h"
#include "detect/detect.h"
#include "landmarks/landmarks.h"
#include "pose/pose.h"
#include "track/track.h"

#define FACES_MAX_NEW 4        /* new detections fitted per frame at most */
#define FACES_MODELS_MAX 200

/* [faces] of config/avatarbox.conf */
struct faces_settings {
    bool enabled;
    int max_faces;             /* 1..TRK_MAX_FACES */
    int detect_budget;         /* detector windows per frame; 0 = a whole sweep per frame */
    bool depth_gating;
    char models[FACES_MODELS_MAX];
    int reanchor_frames;       /* landmarks checked against a fresh detection every N frames (0 = never) */
    int reid_ms;               /* a lost face found again within this time gets its id back (0 = never) */
};
extern const struct avb_cfg_key faces_cfg_keys[];

struct faces_face {
    uint32_t id;               /* stable while tracked; never reused */
    int state;                 /* TRK_ACTIVE (fitted this frame) or TRK_COASTING */
    uint32_t age;
    struct lm_box box;
    struct lm_px_q8 pts[LM_POINTS];   /* one-euro smoothed landmarks, pixel Q8 */
    int pose_ok;
    struct pose_result pose;
};
struct faces_out {
    uint64_t t_ns;
    int n;
    struct faces_face face[TRK_MAX_FACES];
    struct avb_det_stats det;  /* the detector's work in this frame */
    int detected;              /* the detector ran this frame */
};

struct faces;
int faces_init(struct faces **out, const struct faces_settings *s, struct avb_arena *a, int w, int h);
/* Drops every track (a scene cut: the next image is unrelated to the last). */
void faces_reset(struct faces *f);
/* Detector windows per frame from now on (0 = a whole sweep per frame: single images). */
void faces_set_detect_budget(struct faces *f, uint32_t windows);
int faces_frame(struct faces *f, const uint8_t *luma, const uint8_t *avg, const uint16_t *reg_mm,
                uint64_t t_ns, struct faces_out *out);
/* Re-anchors so far (a track's landmarks replaced by a fresh detection's fit; track.h). */
uint32_t faces_reanchor_count(const struct faces *f);

/* Re-anchoring, one track per frame (faces_anchor.c): the detector on a small region around the
 * track that is due (trk_reanchor_due), the landmark fit from the best detection, trk_reanchor.
 * Work: one detector sweep over about (2 box sides)^2 at 0.7..1.4x the track's scale, one fit. */
struct faces_anchor {
    struct trk *trk;
    struct avb_det *det;                /* a detector of its own (the main one keeps its sweep) */
    const struct avb_det_model *dm;
    const struct avb_det_params *dp;
    const struct lm_model *lm;
    int w, h;                           /* image size; stride = w */
    bool depth_gating;                  /* the region's detector is depth-gated (with depth) */
};
int faces_anchor_frame(const struct faces_anchor *a, const uint8_t *luma, const uint8_t *avg, const uint16_t *reg_mm,
                       uint32_t fx_q4);
#endif
