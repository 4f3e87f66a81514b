/* SPDX-License-Identifier: Apache-2.0 */
/* au_synth.h — synthetic expressive faces for the AU tests and the bench: a person (the canonical
 * face pose_canon68_mm with a reproducible per-person shape: scale, brow height, eye size, mouth
 * width, lip thickness, jaw length, small asymmetric noise), displaced per AU channel by a known
 * field (mm in the head frame, docs/au.md table 3), posed, projected through the Kinect pinhole,
 * pixel noise added, and the pose estimated by our PnP (pose_estimate without depth) on the noisy
 * points. With depth, the result is marked POSE_KABSCH and the lifted points are the noisy pixels
 * back-projected at the true depth plus Gaussian depth noise (the Kinect lift's outcome). */
#ifndef AVB_AU_SYNTH_H
#define AVB_AU_SYNTH_H
#include <stdint.h>
#include "au/au.h"

struct as_person { double v[POSE_POINTS][3]; };
struct as_view {
    double yaw, pitch, roll;   /* radians, pose.h convention */
    double t[3];               /* mm */
    double noise_px;
    int depth;                 /* 1: fill the lifted points (POSE_KABSCH) */
    double depth_noise_mm;
};

double as_uniform(uint32_t *s);                /* [0, 1) */
double as_gauss(uint32_t *s);
/* amount 0: exactly the canonical face; 1: a typical person's deviation. */
void as_person_make(struct as_person *p, uint32_t seed, double amount);
/* Displacement of the 68 points at full activation of channel ch (au.h AU_CH_*). */
void as_disp(int ch, double d[POSE_POINTS][3]);
/* One frame: activations a[AU_N_CH] (0..1). Fills pts and pose; returns pose_estimate's result. */
int as_frame(const struct as_person *p, const double *a, const struct as_view *v, uint32_t *seed,
             struct lm_px_q8 pts[POSE_POINTS], struct pose_result *pose);
void as_rot(double yaw, double pitch, double roll, double r[3][3]);
#endif
