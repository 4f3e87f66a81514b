/* SPDX-License-Identifier: Apache-2.0 */
/* runner.h — the stage runner: one frame through every stage, in order, and the result published.
 *
 *   preprocess (Kinect frames) -> faces (track, landmarks, detect, pose) -> au (AU and ARKit
 *   weights per person) -> blend (each face's avatar, driven by its ARKit weights) -> publish
 *
 * This is the only place the stages are wired together: the appliance loop (`avatarbox run` on a
 * Kinect or a replay), `run --input` (video files, image folders, webcams) and `avatarbox faces`
 * (photographs) all call it. Each stage owns its models and its memory rule; the runner adds them
 * up (rn_arena_bytes) and carves everything from one arena at rn_open.
 *
 *   struct rn_config c = { .faces = &s.faces, .blend = &s.blend, .w = 640, .h = 480,
 *                          .kinect = 1, .reg = kin_registration(dev) };
 *   size_t need; rn_arena_bytes(&c, &need);                               (sizing)
 *   struct rn *r; rn_open(&c, &arena, &r);                                (init)
 *   rn_depth_frame(r, &depth_frame, t_ns);                                (each depth frame)
 *   const struct rn_result *res; rn_video_frame(r, &video_frame, t_ns, &res);   (each video frame)
 *   rn_image_frame(r, &rgb_view, &depth_view_or_NULL, t_ns, RN_SCENE_CUT, &res); (RGB input)
 *
 * Depth and video are separate Kinect streams at the same 30 Hz: a depth frame is preprocessed
 * when it arrives and used with the next video frame if it is younger than RN_DEPTH_MAX_AGE_NS.
 *
 * Result: struct rn_result, a plain struct (no pointers), published on every video frame through
 * a triple buffer (core/tbuf.h): the processing thread writes, one reader thread (an output) takes
 * the newest with rn_result_acquire and never blocks the writer. The pointer handed back by the
 * frame functions is the just-published buffer, valid on the calling thread until its next frame
 * call (hooks read it there). The preprocessed images (rn_images) and the avatar meshes
 * (rn_blend_mesh) are processing-thread data, valid until the next frame of their stream.
 *
 * Threads: all rn_* calls except rn_result_acquire on the processing thread. Memory: no allocation
 * after rn_open. Work per frame: the stages' own bounds (faces.h, blend_eval.h). Errors: -errno,
 * logged once by the stage that knows the file or setting. */
#ifndef AVB_RUNNER_H
#define AVB_RUNNER_H
#include <stddef.h>
#include <stdint.h>
#include "blend/blend_basis.h"
#include "blend/blend_cfg.h"
#include "au/au.h"
#include "core/arena.h"
#include "core/view.h"
#include "faces/faces.h"
#include "kinect/kinect.h"
#include "kinect/kin_reg.h"
#include "preprocess/preprocess.h"

#define RN_DEPTH_MAX_AGE_NS 70000000ull /* two 30 Hz periods: an older depth frame is not used */

struct rn_config {
    const struct faces_settings *faces;  /* NULL or !enabled: no face stages (preprocess only) */
    const struct au_settings *au;        /* NULL or !enabled: no AU weights (blend then plays the schedule) */
    const struct blend_settings *blend;  /* NULL or !enabled: no avatar meshes */
    int w, h;                 /* largest image; Kinect frames are PRE_W x PRE_H */
    int kinect;               /* Kinect frames arrive (rn_depth_frame / rn_video_frame) */
    const struct kin_reg *reg; /* the device's registration (NULL: raw depth only, no mm) */
    int still;                /* photographs: every image alone (faces_still), no tracking */
    unsigned pre_outputs;     /* Kinect: preprocess images beyond what the stages read (PRE_OUT_*) */
};

/* The published result of one video frame. */
struct rn_result {
    uint64_t seq;             /* video frames run (1 = the first) */
    uint64_t frame;           /* the source's frame number, 1-based (the Kinect stream's frame count,
                               * or the image's index): what CSV rows are numbered by, gaps included */
    uint64_t t_ns;            /* when the frame reached the runner (core/clock.h) */
    uint64_t t_media_ns;      /* the stages' time of the frame: a Kinect frame's sensor sequence at the
                               * mode's rate from the first frame (the same at any replay speed, a frame
                               * the loop skipped counted); other input: t_ns as given */
    int depth_used;           /* the faces saw registered depth */
    struct faces_out faces;   /* ids, boxes, 68 points, pose, per-point visibility (pose.flags) */
    int au_on;                /* au holds this frame's weights */
    struct au_out au;         /* face i of faces (i < AU_MAX_FACES): AU, ARKit weights, confidences */
    int meshes;               /* avatar meshes evaluated: face i of faces drives mesh i */
    uint64_t faces_ns, blend_ns; /* stage times of this frame */
};

/* rn_image_frame flags: the image is unrelated to the previous one (tracks dropped); search it
 * whole for new faces now instead of within faces.detect_budget (one image, one chance). */
enum { RN_SCENE_CUT = 1, RN_FULL_SEARCH = 2 };

struct rn;
int rn_arena_bytes(const struct rn_config *c, size_t *bytes);
int rn_open(const struct rn_config *c, struct avb_arena *a, struct rn **out);
/* A depth frame of the Kinect: preprocessed (raw, mm, registered) and held for the next video
 * frame. 0 or -errno (mode, size). */
int rn_depth_frame(struct rn *r, const struct kin_frame *f, uint64_t t_ns);
/* A video frame of the Kinect: preprocess, then every stage, then publish. */
int rn_video_frame(struct rn *r, const struct kin_frame *f, uint64_t t_ns, const struct rn_result **out);
/* An RGB image (files, webcams, photographs) with optional registered depth: every stage, then
 * publish. flags: RN_SCENE_CUT drops every track first. */
int rn_image_frame(struct rn *r, const struct avb_rgb *rgb, const struct avb_depth *depth, uint64_t t_ns,
                   unsigned flags, const struct rn_result **out);
/* The source frame number the next rn_image_frame result carries (default: seq + 1). */
void rn_set_frame_number(struct rn *r, uint64_t frame);
/* The newest preprocessed Kinect images (NULL without kinect). */
const struct pre_ctx *rn_images(const struct rn *r);
/* RGB of the newest Kinect video frame (PRE_OUT_RGB, or made now with PRE_OUT_RGB_LAZY), or NULL. */
const uint8_t *rn_video_rgb(struct rn *r);
/* Face i's avatar mesh of the last frame (blend_eval layout, mm Q10 x,y,z per vertex) and the
 * weights that drove it (Q15 per basis target), or NULL. */
const int32_t *rn_blend_mesh(const struct rn *r, int i);
const int16_t *rn_blend_weights(const struct rn *r, int i);
int rn_blend_targets(const struct rn *r);
const struct blend_basis *rn_blend_basis(const struct rn *r); /* NULL without the blend stage */
struct faces *rn_faces(struct rn *r);
/* Reader thread: the newest result since its last call, or NULL. */
const struct rn_result *rn_result_acquire(struct rn *r);
#endif
