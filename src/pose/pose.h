/* SPDX-License-Identifier: Apache-2.0 */
/* pose.h — 3D lift of the 68 landmarks and rigid head pose, in fixed point.
 *
 *   struct pose_params pp; pose_params_default(&pp);                         (init)
 *   struct pose_camera cam; pose_camera_kinect(&cam);                        (init)
 *   struct avb_depth d = { pre.depth.reg_mm, 640, 480, 640 };                 (per frame; NULL = none)
 *   struct pose_result r; pose_estimate(&pose_canon68, &pp, &cam, shape.q8, &d, &r);   (per face)
 *   r.yaw_q16 == 11438 means 0.1745 rad (10 degrees); r.t_mm_q4[2] == 11200 means 700 mm.
 *
 * Frames. Camera: x right, y down, z forward (away from the camera), origin at the optical centre,
 * millimetres. Model (struct pose_model, e.g. pose_canon68 from module posecanon): the same axes
 * for a face looking straight into the camera, upright: x towards the subject's left (image right),
 * y down (chin has the largest y), z away from the viewer (nose tip has the smallest z), origin at
 * the centroid of the 68 points. The pose maps model to camera: p_cam = R p_model + t, so t is where
 * the model centroid sits in the camera frame.
 * Angles: R = Ry(yaw) Rx(pitch) Rz(roll), each a right-handed rotation about the camera axis:
 * yaw about y (positive: the nose turns towards image left, -x), pitch about x (positive: the
 * nose goes down, towards +y), roll about z (positive: the face turns clockwise in the image).
 * q16 radians, |pitch| <= pi/2.
 *
 * Camera model (pose_camera_kinect): pinhole, no distortion, fx = fy = 525 px, principal point
 * (319.5, 239.5) at 640x480: the usual Kinect v1 RGB figures (registered depth is in RGB pixel
 * coordinates, so one camera serves both). All in pixel Q8: 525 px -> 134400, 319.5 -> 81792.
 *
 * With depth (pose_estimate, method POSE_KABSCH):
 *  1. lift: each landmark's depth is the median of the valid readings (z_min..z_max mm) in a
 *     (2r+1)^2 window around its rounded pixel (r = depth_radius <= 3); fewer than 1/3 valid ->
 *     no depth. X = (u - cx) z / fx, Y = (v - cy) z / fy, Z = z, mm_q4.
 *  2. gate: the robust face depth is the median depth of the lifted upper-face points (brows,
 *     nose, eyes: 17..47; hands cover the mouth far more often than the eyes; all points if none
 *     of those has depth); a point more than gate_mm in front of it (provisionally OCCLUDED) or
 *     behind it (provisionally OFF_SURFACE) stays out of the rigid fit.
 *  3. weighted rigid fit (the paper's algorithm 1, weighted Kabsch) by Horn's quaternion method:
 *     weighted centroids, 3x3 covariance H (int64, then block-normalised to Q28 with a shared
 *     exponent), Horn's 4x4 symmetric matrix N (Q28), its eigenvectors by cyclic Jacobi rotations
 *     (CORDIC angles q16_atan2 / q30_sincos, at most POSE_JACOBI_SWEEPS sweeps of 6 rotations);
 *     the eigenvector of the largest eigenvalue is the rotation quaternion (always a proper
 *     rotation, no reflection case). t = centroid_meas - R centroid_model.
 *  4. a point whose 3D residual |p - (R m + t)| exceeds resid_mm is an OUTLIER (the landmark or
 *     this face's shape misfits the rigid model; the point is visible): the fit is repeated once
 *     without it, and the refinement gives its 2D landmark a quarter of its weight.
 *  5. refinement (refine_iters > 0, default 3): Gauss-Newton from the Kabsch pose on the
 *     reprojection error of every landmark that is not occluded plus, for the points used in the
 *     fit, the depth residual (z_meas - Z) scaled by fx/Z into pixels with weight depth_w_q15
 *     (0.25): the 2D landmarks fix the rotation better than depth on the short lever arms of a
 *     face, depth keeps the translation (PnP's weak axis). refine_iters = 0 is the paper's pure
 *     rigid alignment.
 *  6. visibility against the fitted face: with z_fit the camera depth of the fitted model point
 *     (R m + t).z, a point whose measured depth is more than occl_mm in front of z_fit and in
 *     front of the face's nearest fitted point (the nose tip seen frontally) is OCCLUDED (a hand,
 *     an object; the face's own parts hiding one another, the cheek over a turned-away contour
 *     point or the nose over the far eye, are not); more than off_mm behind it is OFF_SURFACE (the background or the far
 *     side beside a contour point: the landmark is visible, its depth is not the face's); a point
 *     without a depth reading on a face that has depth is OCCLUDED (no evidence that it is seen).
 *     The three are exclusive; the provisional flags of step 2 are replaced. Example: a hand
 *     150 mm in front of the mouth gives dz = -150 mm at points 48..67 -> OCCLUDED; a frontal face
 *     with nothing in front: no point OCCLUDED, a few OUTLIERs (jaw contour, nose bridge).
 *  Weights: weight_q15[i] (default 1.0; jaw contour 0.25: a 2D contour point's depth is the cheek
 *  in front of the 3D jaw vertex; inner lips 0.5: they border the mouth opening) times 0 for
 *  points without depth or occluded.
 * Without depth (depth == NULL, or fewer than min_points usable): POSE_PNP, a scaled-orthographic
 * linear start (affine fit, symmetric orthonormalisation) then pnp_iters Gauss-Newton steps on the
 * weighted reprojection error (left-multiplied small rotations, 6x6 normal equations solved by an
 * equilibrated fixed-point Cholesky). Points in front of the face depth keep weight 0; step 6
 * classifies against the PnP pose when a depth map was given.
 * The same outputs either way; r.rms is the 3D residual of the rigid fit (Kabsch) or the
 * reprojection RMS (PnP).
 *
 * Work per face is fixed: 68 x (2r+1)^2 depth reads, 2 fits + 1 + refine_iters passes over 68
 * points (Kabsch), or 2 + pnp_iters passes (PnP); about 30-60 us per face on a 2 GHz x86 core.
 * Q formats of the result: r_q30 identity = 1073741824 on the diagonal; t_mm_q4 and pt_mm_q4 in
 * 1/16 mm; rms_q8 = 640 means 2.5 (mm or px). No allocation, no stdio, thread-safe (no state). Errors: -EINVAL (arguments),
 * -ERANGE (the fit left the valid range: a point behind the camera, a degenerate configuration). */
#ifndef AVB_POSE_H
#define AVB_POSE_H
#include <stdint.h>
#include "core/fixed.h"
#include "core/view.h"
#include "landmarks/landmarks.h"

#define POSE_POINTS LM_POINTS
#define POSE_JACOBI_SWEEPS 10
#define POSE_MAX_RADIUS 3

/* A rigid canonical face: 68 points in the model frame above, mm Q4 (1 mm = 16). */
struct pose_model { mm_q4 pt_mm_q4[POSE_POINTS][3]; };

/* The MediaPipe canonical face's 68 control vertices (module posecanon, generated at build time
 * from build/mesh/face468.obj + vtx68.txt): centred, camera-style axes, mm_q4, and the same in
 * double (mm) for references. */
extern const struct pose_model pose_canon68;
extern const double pose_canon68_mm[POSE_POINTS][3];

struct pose_camera { int32_t fx_q8, fy_q8, cx_q8, cy_q8; };

/* Depth maps registered to the landmark image: struct avb_depth (core/view.h), mm, 0 = no reading. */

struct pose_params {
    int depth_radius;           /* median window half-size, 0..3 (2: 5x5) */
    uint16_t z_min_mm, z_max_mm; /* valid depth readings (400, 4000) */
    uint16_t gate_mm;           /* out of the fit if |z - face depth| > gate (70) */
    uint16_t resid_mm;          /* OUTLIER if the 3D residual after the first fit > this (15) */
    uint16_t occl_mm;           /* OCCLUDED if the depth is this far in front of the fitted face (40) */
    uint16_t off_mm;            /* OFF_SURFACE if this far behind it (50) */
    int min_points;             /* Kabsch needs this many weighted points, else PnP (12) */
    int pnp_iters;              /* Gauss-Newton iterations (10) */
    int refine_iters;           /* Gauss-Newton steps after Kabsch (3; 0 = pure Kabsch) */
    q15_t depth_w_q15;          /* weight of a depth residual against a pixel residual (0.25) */
    q15_t weight_q15[POSE_POINTS]; /* base weight per landmark */
};

/* Per-point flags: DEPTH has a reading; OCCLUDED something in front of the face there (or no
 * reading); USED weighted in the final rigid fit; OUTLIER misfits the rigid model (visible);
 * OFF_SURFACE the reading is behind the face (background beside a contour point; visible);
 * DAMAGED the point lies on an image row lost in transfer (set by the runner from the video
 * frame's marks): its position is a guess, and the AU stage gives it no weight. */
enum { POSE_PT_DEPTH = 1, POSE_PT_OCCLUDED = 2, POSE_PT_USED = 4, POSE_PT_OUTLIER = 8, POSE_PT_OFF_SURFACE = 16,
       POSE_PT_DAMAGED = 32 };
enum { POSE_NONE = 0, POSE_KABSCH = 1, POSE_PNP = 2 };

struct pose_result {
    int method;                          /* POSE_KABSCH or POSE_PNP */
    q30_t r_q30[3][3];                   /* rotation, model -> camera */
    mm_q4 t_mm_q4[3];                    /* model centroid in the camera frame */
    q16_t yaw_q16, pitch_q16, roll_q16;  /* radians */
    mm_q4 pt_mm_q4[POSE_POINTS][3];      /* lifted points, camera frame (valid if POSE_PT_DEPTH) */
    uint8_t flags[POSE_POINTS];
    int n_used;                          /* points with weight > 0 in the final fit */
    mm_q4 face_z_mm_q4;                  /* robust face depth (0 without depth) */
    int32_t rms_q8;                      /* Kabsch: 3D residual RMS, mm Q8; PnP: reprojection px Q8 */
};

void pose_params_default(struct pose_params *p);
void pose_camera_kinect(struct pose_camera *c);

/* The whole stage for one face: pts = 68 landmarks in pixel Q8 (lm_shape.q8), depth may be NULL. */
int pose_estimate(const struct pose_model *m, const struct pose_params *p, const struct pose_camera *c,
                  const struct lm_px_q8 *pts, const struct avb_depth *depth, struct pose_result *out);

/* Steps, exposed for tests and for stages that want only part of it. */
/* Step 1+2: fills out->pt_mm_q4, flags (DEPTH, provisional OCCLUDED / OFF_SURFACE from the gate)
 * and face_z; returns the number of points with depth inside the gate. */
int pose_lift(const struct pose_params *p, const struct pose_camera *c, const struct lm_px_q8 *pts,
              const struct avb_depth *depth, struct pose_result *out);
/* Weighted rigid fit meas ~ R model + t over n <= POSE_POINTS points (mm_q4), w in Q15 (0 = unused).
 * rms_q8 (may be NULL): weighted 3D residual RMS, mm Q8. -ERANGE with fewer than 3 weighted points. */
int pose_kabsch(const mm_q4 (*model)[3], const mm_q4 (*meas)[3], const q15_t *w, int n,
                q30_t r_q30[3][3], mm_q4 t_mm_q4[3], int32_t *rms_q8);
/* Perspective-n-point: pixel Q8 observations, model mm_q4, weights Q15; iters Gauss-Newton steps. */
int pose_pnp(const mm_q4 (*model)[3], const struct lm_px_q8 *pts, const q15_t *w, int n,
             const struct pose_camera *c, int iters, q30_t r_q30[3][3], mm_q4 t_mm_q4[3], int32_t *rms_q8);
/* Gauss-Newton from the given r, t: reprojection (weights w) plus, if meas is not NULL, depth
 * residuals of meas[i][2] (weights wz). */
int pose_refine(const mm_q4 (*model)[3], const struct lm_px_q8 *pts, const q15_t *w, const mm_q4 (*meas)[3],
                const q15_t *wz, int n, const struct pose_camera *c, int iters, q30_t r_q30[3][3], mm_q4 t_mm_q4[3]);
/* R = Ry(yaw) Rx(pitch) Rz(roll) -> the three angles (q16 radians). */
void pose_euler(const q30_t r_q30[3][3], q16_t *yaw, q16_t *pitch, q16_t *roll);
#endif
