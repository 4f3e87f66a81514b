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
 * detector's budget and at most FACES_MAX_NEW fits of new detections; no allocation after init.
 * Detector (faces.detector): auto (default) = hog for photographs and video files (the caller
 * resolves it: `avatarbox run --input`, `avatarbox faces`), haar in faces_init, i.e. the Kinect
 * loop, which needs the Haar path's per-frame budget and depth gating; hog = dlib's HOG detector, fixed path, no upsampling (faces
 * from ~80 px), a whole pyramid per detection frame, its box used directly as the landmark box
 * (the model was trained on those boxes), no depth gating; haar = the depth-gated, budgeted
 * cascade, its box mapped by avb_det_box_to_dlib.
 * Models: build/models/lm68.bin and face_hog.bin or face_cascade.bin (faces.models folder). */
#ifndef AVB_FACES_H
#define AVB_FACES_H
#include <stdbool.h>
#include <stdint.h>
#include "core/arena.h"
#include "core/config.h"
#include "detect/detect.h"
#include "detect/hog.h"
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
    int detector;              /* FACES_DET_AUTO, FACES_DET_HOG (dlib's HOG, its box is the landmark box), FACES_DET_HAAR */
};
enum { FACES_DET_AUTO, FACES_DET_HOG, FACES_DET_HAAR };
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
#endif
