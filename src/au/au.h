/* SPDX-License-Identifier: Apache-2.0 */
/* au.h — the Action-Unit engine: calibration-free AU weights for every tracked face.
 *
 *   struct au *au; au_open(&settings.au, &cam, arena, &au);          (init; au_arena_bytes(s) bytes)
 *   struct au_face_in in[n] = { { id, active, pts_q8, &pose, pose_ok }, ... };
 *   struct au_out out; au_frame(au, in, n, t_ns, &out);               (per frame, processing thread)
 *   out.face[k].w_q15[AU_CH_AU12_L] == 16384 means the left lip-corner puller at 0.5.
 *
 * Per face and frame (docs/au.md has the equations):
 *  1. the 68 landmarks go into the head's own frame with the pose: the camera ray of the 2D
 *     point cut with the plane through the model point parallel to the face (the head-frame plane
 *     z = model z; with point_depth, POSE_PT_DEPTH and not POSE_PT_OCCLUDED: the lifted point
 *     pose.pt_mm_q4 instead); then h = R^T (p - t), with depth R, t (and the angles of steps 3 and 5) from
 *     the rigid fit (pose_kabsch) of the lifted eye corners and nose points 27-35, which no
 *     expression moves, to the canonical model (the pose's own R, t without depth);
 *  2. the measurements of au_measures.def, normalised by the inter-ocular distance (eye centres
 *     from the corners), q16;
 *  3. a sample weight (q15) per measurement: distance (full up to near_mm, then (near/z)^2),
 *     frontality (1 - (yaw/yaw_max)^2)(1 - (pitch/pitch_max)^2), and for L/R rows the side turning
 *     away (1 - max(0, sin yaw_away)); 0 when one of its landmarks is occluded. Uncertainty per
 *     sample sigma = landmark_noise_px (z/fx) / IOD x sqrt(1/|A| + 1/|B|) / sqrt(frontality);
 *  4. the person's weighted, decayed histogram of each measurement takes the sample; an
 *     incremental weighted 1-D k-means with 3 clusters (min / rest / max) over the histogram plus
 *     the population priors gives the person's range (seeded at the histogram's mode, a soft
 *     argmax; rest window rest -/+ min(floor span / 2, 3 sigma); samples split between the two
 *     bins around them, so every step is continuous in the data; a known person's centroids take
 *     range_step of each refresh's move; at most refresh_budget measurement refreshes per frame
 *     over all faces, round robin);
 *  5. two-sided weight w2 = (m - rest)/(max - rest) above rest, (m - rest)/(rest - min) below,
 *     clamped to -1..1; a noise-band filter (the part of a change beyond attack_sigmas x sigma
 *     passes at once, base cutoff scaled down for noisy samples, raised to follow_hz while the
 *     low-passed innovation stays beyond 0.5..0.9 of the band on a near-frontal head, a left /
 *     right row reading both sides' innovations together where they agree; the nose-wing and
 *     mouth-width pairs read the mean of their two sides on a turned head); a dead zone near rest
 *     growing with sigma, opened by such an onset (for a left / right row as far as the other side
 *     agrees) while the weight reads beyond it; the band and the dead zone take each row's own measured noise
 *     (a clipped running mean of the frame-to-frame change over the model's sigma, per person)
 *     where it is below the model's, down to noise_floor of it; one-sided channels = the
 *     positive or negative part;
 *  6. the 52 ARKit weights from config/arkit.def.
 * Person memory: AU_MAX_PERSONS slots keyed by track id, least recently seen evicted; a person not
 * seen for retain_s is dropped; au_link() hands a person over to a new track id.
 *
 * Q formats: measurements and ranges q16 (IOD units; head angles q16 rad): 0.3859 -> 25291;
 * weights and confidences q15 (0.5 -> 16384, 1.0 saturates to 32767); points mm_q4 (head-frame
 * points mm Q12, camera rays Q30 and sigma Q24 internally: 0.25 -> 268435456 in Q30; the learnt
 * rows' measurements, histogram moments, centroids and ranges Q24 internally: 0.0419 -> 702965;
 * the measured noise q16 as a ratio to the model's sigma: 1.04 -> 68140).
 * Threads: one caller (the processing thread); au_out is a plain struct, copy it into a triple
 * buffer. Memory: everything from the arena at au_open, nothing after; work per frame bounded by
 * n <= AU_MAX_FACES faces x (68 points + AU_N_MEAS measurements) + refresh_budget x
 * kmeans_iters x AU_BINS. Errors: -EINVAL (arguments, named in the log), -ENOMEM (arena). */
#ifndef AVB_AU_H
#define AVB_AU_H
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include "core/arena.h"
#include "core/config.h"
#include "core/fixed.h"
#include "landmarks/landmarks.h"
#include "pose/pose.h"

#define AU_MAX_FACES 4      /* faces per frame (= TRK_MAX_FACES) */
#define AU_MAX_PERSONS 8    /* person slots (compile-time maximum of au.max_persons) */
#define AU_BINS 64          /* histogram bins per measurement */
#define AU_ARKIT_N 52

enum au_kind { AU_K_DY = 1, AU_K_DX, AU_K_YAW, AU_K_PITCH, AU_K_ROLL };

enum au_channel {
#define AU_CH(id, facs, side, name) AU_CH_##id,
#include "au/au_channels.def"
#undef AU_CH
    AU_N_CH,
    AU_CH_NONE = -1
};

enum au_measure {
#define AU_MEAS(id, ...) AU_M_##id,
#include "au/au_measures.def"
#undef AU_MEAS
    AU_N_MEAS
};

/* The rows the 2D landmark model misplaces on a turned neutral face (the nose wing, the mouth
 * corner against the nose midline: up to 2 mm at 10..15 degrees of yaw on the default scene):
 * their weight is held while the head is turned beyond hold_yaw_deg / hold_pitch_deg. */
static inline int au_measure_pose_held(int m)
{
    return m == AU_M_NOSE_L || m == AU_M_NOSE_R || m == AU_M_WIDTH_L || m == AU_M_WIDTH_R;
}

/* 1: row m is one the landmark fit misplaces while the head turns (it lags the face: the nose
 * wings, the mouth corners (height and width) and the chin; move_sigma). */
static inline int au_measure_move_misfit(int m)
{
    return au_measure_pose_held(m) || m == AU_M_CORNER_L || m == AU_M_CORNER_R || m == AU_M_CHIN;
}

enum au_arkit {
#define ARKIT(name, c0, g0, c1, g1, c2, g2) AU_ARKIT_##name,
#include "../../config/arkit.def"   /* relative to this header */
#undef ARKIT
    AU_ARKIT_COUNT
};
_Static_assert(AU_ARKIT_COUNT == AU_ARKIT_N, "config/arkit.def must list the 52 ARKit blendshapes");

struct au_measure_info {
    const char *name;
    int kind, side;             /* AU_K_*, 'L' / 'R' / 'B' */
    int8_t a[3], b[3];          /* landmark indices, -1 unused */
    int ch_pos, ch_neg;         /* AU_CH_* or AU_CH_NONE */
    double p_min, p_rest, p_max;
    q16_t p_min_q16, p_rest_q16, p_max_q16;
};
struct au_channel_info { const char *name; int facs, side; };
extern const struct au_measure_info au_measures[AU_N_MEAS];
extern const struct au_channel_info au_channels[AU_N_CH];
/* The ARKit rows: up to three (channel, gain_pct) terms, weight = clamp(sum gain/100 x w_ch, 0, 1). */
struct au_arkit_info { const char *name; int ch[3]; int gain_pct[3]; };
extern const struct au_arkit_info au_arkit[AU_ARKIT_N];

/* [au] of config/avatarbox.conf (au_cfg.c; docs/au.md "Settings"). */
struct au_settings {
    bool enabled;
    int max_persons;          /* 1..AU_MAX_PERSONS person slots */
    int refresh_budget;       /* k-means refreshes (one measurement of one person) per frame */
    int kmeans_iters;         /* Lloyd iterations per refresh */
    double half_life_s;       /* histogram decay half-life, in seconds of observation (30 fps) */
    double prior_frames;      /* prior mass of the population min and max, in frames of full weight */
    double prior_rest_frames; /* prior mass of the population rest (small: the person's rest takes over fast) */
    double learn_gate_s;      /* after this much observation, samples read as expressive learn at expressive_weight */
    double span_floor;        /* rest->max and rest->min spans at least this fraction of the prior's */
    double retain_s;          /* a person unseen this long is forgotten */
    double dead_zone;         /* |w2| below this reads 0 (rescaled so 1 stays 1) */
    double filter_min_hz;     /* weight filter cutoff for small changes */
    int near_mm;              /* full distance weight up to here, then (near/z)^2 */
    double yaw_max_deg;       /* frontality weight 0 at this yaw */
    double pitch_max_deg;     /* frontality weight 0 at this pitch */
    double conf_min;          /* below this sample weight: no learning, the weight is held */
    double landmark_noise_px; /* expected landmark noise (px rms): the samples' uncertainty */
    double attack_sigmas;     /* the part of a change beyond this many sigmas (+0.01) passes at once */
    double noise_dead_zone;   /* the dead zone grows by this x the weight's sigma */
    double turn_sigma;        /* uncertainty added per unit of sin^2 yaw + sin^2 pitch (IOD): pose and landmark errors of a turned head */
    double expressive_weight; /* learning weight of samples read as expressive (|w2| 0.2..0.4 smoothstep) */
    double hold_yaw_deg;      /* the weights follow fully up to this yaw, are held from twice it (smoothstep between) */
    double hold_pitch_deg;    /* the same for pitch */
    double range_step;        /* share of each refresh's k-means move the centroids take (after learn_gate_s; 1 before) */
    bool point_depth;         /* measure each landmark at its own lifted depth (false: on the face plane of the depth head frame) */
    double trend_hz;          /* cutoff of the low-passed innovation of the weight filter (the trend detector) */
    double follow_hz;         /* filter cutoff while that trend persists beyond the noise band (0: off) */
    double follow_yaw_deg;    /* the fast follow applies up to this yaw, not from twice it (smoothstep between) */
    double sym_yaw_deg;       /* nose-wing and mouth-width rows: own side up to this yaw, the pair's mean from twice it */
    double noise_floor;       /* the filter's sigma shrinks to the measured frame-to-frame noise of the row, not below this share of the model's (1: off) */
    bool pair_onset;          /* a left / right row's fast follow reads both sides' trends together where they agree */
    double onset_open;        /* share of the dead zone a consistent onset opens (kept while the weight reads beyond half the zone; 0: off) */
    double move_sigma;        /* uncertainty (IOD) added to the nose-wing, mouth-corner, mouth-width and chin rows while the head clearly turns (0: off) */
};
extern const struct avb_cfg_key au_cfg_keys[];
/* The documented defaults (the same text as au_cfg_keys), for callers without a config file. */
void au_settings_default(struct au_settings *s);

struct au_face_in {
    uint32_t id;                    /* track id, stable while tracked (0 = none) */
    int active;                     /* landmarks fitted this frame (0: the track coasts) */
    const struct lm_px_q8 *pts;     /* 68 landmarks, pixel Q8 (those the pose was fitted to) */
    const struct pose_result *pose; /* method POSE_KABSCH (depth) or POSE_PNP */
    int pose_ok;
    const struct lm_px_q8 *pts_raw; /* the unsmoothed fit, pixel Q8, measured instead of pts (NULL: pts);
                                     * with depth each raw point is lifted at its pts point's depth */
};

struct au_face_out {
    uint32_t id;
    int valid;                      /* 1: measured this frame; 0: held (coasting, no pose, extreme) */
    uint32_t frames;                /* frames this person has been measured (learning maturity) */
    q15_t sample_w_q15;             /* distance x frontality weight of this frame */
    q16_t meas_q16[AU_N_MEAS];      /* this frame's measurements (IOD units; angles rad) */
    q16_t sigma_q16[AU_N_MEAS];     /* their uncertainty (same units; Q16_MAX when not measured) */
    q16_t range_q16[AU_N_MEAS][3];  /* the person's min / rest / max in use */
    q15_t two_q15[AU_N_MEAS];       /* two-sided weights -1..1, filtered, dead zone applied */
    q15_t w_q15[AU_N_CH];           /* one-sided AU channel weights 0..1 */
    q15_t conf_q15[AU_N_CH];        /* their confidence 0..1 */
    q15_t arkit_q15[AU_ARKIT_N];    /* ARKit blendshape weights 0..1, Apple's order */
    mm_q4 pt_cam_mm_q4[POSE_POINTS][3]; /* the 68 points used, camera frame (OpenFace X/Y/Z) */
};
struct au_out {
    uint64_t t_ns;
    int n;                          /* faces, in the order of the input */
    struct au_face_out face[AU_MAX_FACES];
};

struct au;
/* Arena bytes au_open takes for these settings (alignment slack included). */
size_t au_arena_bytes(const struct au_settings *s);
/* cam: the landmark camera (NULL: pose_camera_kinect). */
int au_open(const struct au_settings *s, const struct pose_camera *cam, struct avb_arena *a, struct au **out);
/* n <= AU_MAX_FACES faces of one frame at t_ns (monotonic). */
int au_frame(struct au *au, const struct au_face_in *faces, int n, uint64_t t_ns, struct au_out *out);
/* Track new_id is the same person as old_id (a track that returned): the person's ranges move to
 * new_id. -ENOENT if old_id is not remembered, -EEXIST if new_id already has measured frames. */
int au_link(struct au *au, uint32_t new_id, uint32_t old_id);
/* Drops the person of this track id (-ENOENT if unknown). */
int au_forget(struct au *au, uint32_t id);
/* Is a person with this id remembered (1/0)? */
int au_known(const struct au *au, uint32_t id);

/* The measurement that drives channel ch, with *sign = +1 (its max side) or -1 (its min side); -1 if none. */
int au_channel_source(int ch, int *sign);
/* ARKit weights from channel weights (used by au_frame; exposed for tests and other sources). */
void au_arkit_weights(const q15_t w_q15[AU_N_CH], q15_t arkit_q15[AU_ARKIT_N]);

/* ---- OpenFace 2.0 FeatureExtraction CSV (au_csv.c; pure, no allocation, no stdio) ---- */
#define AU_CSV_ROW_MAX 8192
struct au_csv_in {
    uint32_t frame;                 /* 1-based, as OpenFace numbers frames */
    uint32_t face_id;
    uint64_t t_ns;                  /* timestamp, written in seconds */
    q15_t confidence_q15;
    int success;
    const struct pose_result *pose; /* pose_Tx.. from t_mm_q4, pose_Rx.. from r_q30 (R = Rx Ry Rz) */
    const struct lm_px_q8 *pts;     /* x_i, y_i */
    const struct au_face_out *au;   /* X_i.. from pt_cam_mm_q4, AUs, ARKit */
};
/* Header line (with '\n') into buf; returns its length, -ENOSPC if cap is too small. */
int au_csv_header(char *buf, size_t cap);
/* One row (with '\n'); returns its length, -ENOSPC, -EINVAL (NULL pointers). */
int au_csv_row(const struct au_csv_in *in, char *buf, size_t cap);
#endif
