/* SPDX-License-Identifier: Apache-2.0 */
#include "runner/runner.h"
#include <errno.h>
#include <string.h>
#include "blend/blend_basis.h"
#include "blend/blend_eval.h"
#include "blend/blend_sched.h"
#include "core/clock.h"
#include "core/log.h"
#include "core/paths.h"
#include "core/tbuf.h"

#define M "runner"
#define BLEND_ARENA_BYTES (4u << 20) /* basis (~0.2 MB), BLEND_MAX_FACES meshes, the schedule */

struct rn {
    struct rn_config c;
    struct faces_settings fs;  /* c.faces with faces.detector = auto resolved for this input */
    struct pre_ctx pre;       /* Kinect frames */
    int have_pre;
    uint64_t depth_t_ns;      /* when the newest depth frame was preprocessed (0: none yet) */
    uint8_t *luma, *avg;      /* RGB input: the two greys, w x h */
    struct faces *faces;
    struct au *au;            /* NULL: no AU engine */
    struct au_face_in au_in[AU_MAX_FACES];
    /* blend: face i of the result drives mesh i, with its ARKit weights (the schedule without AUs) */
    struct blend_map arkit_map;
    struct blend_basis basis;
    struct blend_eval blend;
    struct blend_sched *sched;
    int blend_on;
    uint64_t t_first_ns;
    /* the stages' clock on Kinect frames: the sensor's frame sequence at its frame rate */
    int have_media;
    uint32_t media_seq;       /* frame_seq of the last video frame */
    uint64_t media_ns, media_wall_ns;
    uint64_t seq;
    uint64_t next_frame;      /* 0: seq */
    struct rn_result res[3];
    struct avb_tbuf tb;
};

static int faces_on(const struct rn_config *c) { return c->faces && c->faces->enabled; }
static int blend_wanted(const struct rn_config *c) { return faces_on(c) && c->blend && c->blend->enabled; }
static int au_wanted(const struct rn_config *c) { return faces_on(c) && c->au && c->au->enabled; }

int rn_arena_bytes(const struct rn_config *c, size_t *bytes)
{
    size_t n = sizeof(struct rn) + 4096;
    size_t npix = (size_t)c->w * (size_t)c->h;
    if (c->kinect) n += pre_arena_bytes(1, c->pre_outputs); /* the calibration arrives after sizing: counted */
    else n += 2 * npix + 128;
    if (faces_on(c)) {
        size_t fb;
        struct faces_settings fs = *c->faces;
        faces_settings_resolve(&fs, c->kinect);
        int r = faces_arena_bytes(&fs, c->w, c->h, &fb);
        if (r) return r;
        n += fb;
    }
    if (au_wanted(c)) n += au_arena_bytes(c->au);
    if (blend_wanted(c)) n += BLEND_ARENA_BYTES;
    *bytes = n;
    return 0;
}

static int blend_open(struct rn *r, struct avb_arena *a)
{
    const struct blend_settings *b = r->c.blend;
    char path[AVB_PATH_MAX] = "";
    int e = avb_path_find(AVB_PATH_BASIS, b->basis, NULL, path, sizeof path, NULL);
    if (!e) e = blend_basis_load(a, path, &r->basis);
    if (e) { LOG_E(M, "%s: the basis is needed by the blend stage (make builds it; or blend.enabled = false)", path[0] ? path : "face.avbs"); return e; }
    int max = r->c.faces->max_faces < BLEND_MAX_FACES ? r->c.faces->max_faces : BLEND_MAX_FACES;
    if ((e = blend_eval_init(&r->blend, a, &r->basis, max)) != 0) return e;
    r->sched = AVB_ARENA_NEW(a, struct blend_sched, 1, "blend schedule");
    if (!r->sched) return -ENOMEM;
    e = b->schedule[0] ? blend_sched_load(r->sched, b->schedule, &r->basis)
                       : blend_sched_parse(r->sched, blend_sched_demo, "built-in demo", &r->basis);
    if (e) return e;
    r->blend_on = 1;
    if (r->au) {
        const char *names[AU_ARKIT_N];
        for (int k = 0; k < AU_ARKIT_N; k++) names[k] = au_arkit[k].name;
        int got = blend_map_names(&r->arkit_map, &r->basis, names, AU_ARKIT_N);
        LOG_I(M, "blend stage: %d targets x %d vertices, driven by the AU engine's ARKit weights (%d of %d have a target)",
              r->basis.n_targets, r->basis.n_vertices, got, AU_ARKIT_N);
    } else {
        LOG_I(M, "blend stage: %d targets x %d vertices, weights from %s", r->basis.n_targets, r->basis.n_vertices,
              b->schedule[0] ? b->schedule : "the built-in demo schedule");
    }
    return 0;
}

int rn_open(const struct rn_config *c, struct avb_arena *a, struct rn **out)
{
    *out = NULL;
    if (c->w <= 0 || c->h <= 0 || (c->kinect && (c->w != PRE_W || c->h != PRE_H))) {
        LOG_E(M, "open: image size %dx%d (Kinect frames are %dx%d)", c->w, c->h, PRE_W, PRE_H);
        return -EINVAL;
    }
    struct rn *r = AVB_ARENA_NEW(a, struct rn, 1, "runner");
    if (!r) return -ENOMEM;
    memset(r, 0, sizeof *r);
    r->c = *c;
    if (faces_on(c)) {
        r->fs = *c->faces;
        faces_settings_resolve(&r->fs, c->kinect);
        r->c.faces = &r->fs;
    }
    int e = 0;
    if (c->kinect) {
        if ((e = pre_init(&r->pre, c->reg, c->pre_outputs, a)) != 0) return e;
        r->have_pre = 1;
    } else {
        r->luma = AVB_ARENA_NEW(a, uint8_t, (size_t)c->w * c->h, "runner luma");
        r->avg = AVB_ARENA_NEW(a, uint8_t, (size_t)c->w * c->h, "runner avg grey");
        if (!r->luma || !r->avg) return -ENOMEM;
    }
    if (faces_on(c)) {
        uint64_t t0 = avb_now_ns();
        if ((e = faces_open(&r->fs, a, c->w, c->h, &r->faces)) != 0) return e;
        char lm[AVB_PATH_MAX];
        if (faces_model_path(c->faces, FACES_LM_MODEL, lm, sizeof lm)) lm[0] = 0;
        char *slash = strrchr(lm, '/');
        if (slash) *slash = 0;
        LOG_I(M, "face stages ready (models from %s loaded in %.0f ms)", lm, (avb_now_ns() - t0) / 1e6);
    }
    if (au_wanted(c)) {
        struct pose_camera cam;
        pose_camera_kinect(&cam);
        if ((e = au_open(c->au, &cam, a, &r->au)) != 0) return e;
    }
    if (blend_wanted(c) && (e = blend_open(r, a)) != 0) return e;
    if ((e = avb_tbuf_init(&r->tb, &r->res[0], &r->res[1], &r->res[2])) != 0) return e;
    *out = r;
    return 0;
}

int rn_depth_frame(struct rn *r, const struct kin_frame *f, uint64_t t_ns)
{
    if (!r->have_pre) return -EINVAL;
    int e = pre_depth_frame(&r->pre, f);
    if (e == 0) r->depth_t_ns = t_ns;
    return e;
}

/* The AU engine on every face of the frame (at most AU_MAX_FACES, in the faces' order). */
static void run_au(struct rn *r, uint64_t t_ns, struct rn_result *res)
{
    int n = res->faces.n < AU_MAX_FACES ? res->faces.n : AU_MAX_FACES;
    for (int i = 0; i < n; i++) {
        const struct faces_face *f = &res->faces.face[i];
        r->au_in[i] = (struct au_face_in){ f->id, f->state == TRK_ACTIVE, f->pts, &f->pose, f->pose_ok, f->pts_raw };
    }
    res->au_on = au_frame(r->au, r->au_in, n, t_ns, &res->au) == 0;
    if (!res->au_on) res->au.n = 0;
}

/* Face i's weights: its ARKit weights from the AU engine, or without it the schedule at time t
 * (its faces cycle); then every face's mesh. */
static void run_blend(struct rn *r, uint64_t now, struct rn_result *res)
{
    uint64_t t0 = avb_now_ns();
    int32_t t_ms = (int32_t)(((now - r->t_first_ns) / 1000000ull) % (uint64_t)(r->sched->duration_ms + 1));
    int n = res->faces.n < r->blend.max_faces ? res->faces.n : r->blend.max_faces;
    for (int i = 0; i < n; i++) {
        if (res->au_on && i < res->au.n) blend_eval_set(&r->blend, i, &r->arkit_map, res->au.face[i].arkit_q15);
        else if (!r->au) blend_sched_sample(r->sched, t_ms, i % r->sched->n_faces, r->basis.n_targets, blend_eval_weights(&r->blend, i));
        else memset(blend_eval_weights(&r->blend, i), 0, sizeof(int16_t) * (size_t)r->basis.n_targets);
    }
    if (n && blend_eval_faces(&r->blend, n) == 0) res->meshes = n;
    res->blend_ns = avb_now_ns() - t0;
}

/* The stages after preprocess, on one image; fills the write buffer and publishes it. */
/* Points of each face on an image row lost in transfer (bad: bit y = row y, pre_video.bad_rows;
 * NULL = an intact frame) get POSE_PT_DAMAGED; returns how many. */
static int mark_damaged_points(const uint64_t *bad, int h, struct faces_out *fo)
{
    int n = 0;
    if (!bad) return 0;
    for (int i = 0; i < fo->n; i++) {
        struct faces_face *f = &fo->face[i];
        for (int k = 0; k < LM_POINTS && k < POSE_POINTS; k++) {
            int y = (f->pts_raw[k].y + 128) >> 8;
            if (y >= 0 && y < h && ((bad[y >> 6] >> (y & 63)) & 1)) { f->pose.flags[k] |= POSE_PT_DAMAGED; n++; }
        }
    }
    return n;
}

/* wall_ns: when the frame reached the runner; t_ns: the stages' time of the frame (media_time). */
static int run_stages(struct rn *r, const struct avb_grey *luma, const struct avb_grey *avg,
                      const uint64_t *bad_rows, const struct avb_depth *depth, uint64_t wall_ns, uint64_t t_ns,
                      const struct rn_result **out)
{
    struct rn_result *res = avb_tbuf_write_buf(&r->tb);
    if (!r->seq) r->t_first_ns = t_ns;
    res->seq = ++r->seq;
    res->frame = r->next_frame ? r->next_frame : res->seq;
    r->next_frame = 0;
    res->t_ns = wall_ns;
    res->t_media_ns = t_ns;
    res->depth_used = avb_depth_present(depth);
    res->meshes = 0;
    res->faces_ns = res->blend_ns = 0;
    res->faces.n = 0;
    res->au_on = 0;
    res->au.n = 0;
    if (r->faces) {
        uint64_t t0 = avb_now_ns();
        int n = r->c.still ? faces_still(r->faces, luma, avg, depth, &res->faces)
                           : faces_frame(r->faces, luma, avg, depth, t_ns, &res->faces);
        res->faces_ns = avb_now_ns() - t0;
        if (n < 0) return n;
        mark_damaged_points(bad_rows, avg->h, &res->faces);
        if (r->au && !r->c.still) run_au(r, t_ns, res);
        if (r->blend_on) run_blend(r, t_ns, res);
    }
    avb_tbuf_publish(&r->tb);
    if (out) *out = res;
    return 0;
}

/* The time the stages see for a Kinect video frame: the sensor's frame sequence at the mode's rate,
 * so a frame the loop skipped still counts, and the filters (landmark smoothing, AU onsets, track
 * timeouts) behave the same whether the replay runs at the sensor's pace, slower, or as fast as the
 * loop takes it (SPEED=0). A sequence that restarts (a reconnect) continues from the last time plus
 * the wall-clock gap. Starts at the first frame's wall time. */
static uint64_t media_time(struct rn *r, const struct kin_frame *f, uint64_t wall_ns)
{
    const uint64_t period_ns = 1000000000ull / (f->mode->fps ? f->mode->fps : 30);
    uint32_t seq = f->info->frame_seq;
    if (!r->have_media) r->media_ns = wall_ns;
    else if (seq > r->media_seq) r->media_ns += (uint64_t)(seq - r->media_seq) * period_ns;
    else r->media_ns += wall_ns > r->media_wall_ns ? wall_ns - r->media_wall_ns : period_ns;
    r->have_media = 1;
    r->media_seq = seq;
    r->media_wall_ns = wall_ns;
    return r->media_ns;
}

int rn_video_frame(struct rn *r, const struct kin_frame *f, uint64_t t_ns, const struct rn_result **out)
{
    if (!r->have_pre) return -EINVAL;
    int e = pre_video_frame(&r->pre, f);
    if (e) return e;
    const uint64_t *bad = r->pre.video.bad_rows_any ? r->pre.video.bad_rows : NULL;
    struct avb_grey luma = { r->pre.video.grey, PRE_W, PRE_H, PRE_W };
    struct avb_grey avg = { r->pre.video.grey_avg, PRE_W, PRE_H, PRE_W };
    int fresh = r->pre.depth.reg_mm && r->depth_t_ns && t_ns - r->depth_t_ns < RN_DEPTH_MAX_AGE_NS;
    struct avb_depth depth = { fresh ? r->pre.depth.reg_mm : NULL, PRE_W, PRE_H, PRE_W };
    r->next_frame = f->info->frame_seq;
    return run_stages(r, &luma, &avg, bad, &depth, t_ns, media_time(r, f, t_ns), out);
}

int rn_image_frame(struct rn *r, const struct avb_rgb *rgb, const struct avb_depth *depth, uint64_t t_ns,
                   unsigned flags, const struct rn_result **out)
{
    if (!r->luma || !rgb || !rgb->px || rgb->w <= 0 || rgb->h <= 0 || rgb->w > r->c.w || rgb->h > r->c.h) {
        LOG_E(M, "image %dx%d: larger than the runner's %dx%d or not an RGB input runner", rgb ? rgb->w : 0,
              rgb ? rgb->h : 0, r->c.w, r->c.h);
        return -EINVAL;
    }
    for (int y = 0; y < rgb->h; y++) {
        const uint8_t *row = rgb->px + (size_t)y * (size_t)rgb->stride;
        pre_rgb_to_luma(row, r->luma + (size_t)y * rgb->w, (size_t)rgb->w);
        pre_rgb_to_avg(row, r->avg + (size_t)y * rgb->w, (size_t)rgb->w);
    }
    if ((flags & RN_SCENE_CUT) && r->faces) faces_reset(r->faces);
    if (r->faces) faces_set_detect_budget(r->faces, (flags & RN_FULL_SEARCH) ? 0 : (uint32_t)r->c.faces->detect_budget);
    struct avb_grey luma = { r->luma, rgb->w, rgb->h, rgb->w };
    struct avb_grey avg = { r->avg, rgb->w, rgb->h, rgb->w };
    return run_stages(r, &luma, &avg, NULL, depth, t_ns, t_ns, out);
}

void rn_set_frame_number(struct rn *r, uint64_t frame) { r->next_frame = frame; }

const struct pre_ctx *rn_images(const struct rn *r) { return r->have_pre ? &r->pre : NULL; }
const uint8_t *rn_video_rgb(struct rn *r) { return r->have_pre ? pre_video_rgb(&r->pre) : NULL; }
struct faces *rn_faces(struct rn *r) { return r->faces; }
int rn_blend_targets(const struct rn *r) { return r->blend_on ? r->basis.n_targets : 0; }
const struct blend_basis *rn_blend_basis(const struct rn *r) { return r->blend_on ? &r->basis : NULL; }

const int32_t *rn_blend_mesh(const struct rn *r, int i)
{
    return r->blend_on && i >= 0 && i < r->blend.max_faces ? blend_eval_mesh(&r->blend, i) : NULL;
}

const int16_t *rn_blend_weights(const struct rn *r, int i)
{
    return r->blend_on && i >= 0 && i < r->blend.max_faces
               ? r->blend.w_q15 + (long)i * r->basis.n_targets : NULL;
}

const struct rn_result *rn_result_acquire(struct rn *r) { return avb_tbuf_acquire(&r->tb); }
