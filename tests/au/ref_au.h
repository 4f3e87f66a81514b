/* SPDX-License-Identifier: Apache-2.0 */
/* ref_au.h — the AU stage in double precision: the same algorithm as src/au/au.c (head frame,
 * measurements, sample weights, decayed histograms, budgeted weighted k-means, two-sided
 * weights, filter, dead zone, channels, ARKit), written directly from docs/au.md, for tests. */
#ifndef AVB_REF_AU_H
#define AVB_REF_AU_H
#include "au/au.h"

#define REF_N_LEARN AU_M_YAW

struct ref_person {
    uint32_t id;
    int used, observed, filt_init;
    uint64_t last_ns, last_meas_ns;
    uint32_t frames;
    double gate[AU_N_MEAS];
    double c[AU_N_MEAS][3], filt[AU_N_MEAS], trend[AU_N_MEAS], base[AU_N_MEAS], sigw[AU_N_MEAS], sig[AU_N_MEAS];
    double yaw_last;   /* the yaw row's last value (the turning head's frame-to-frame step) */
    double open[AU_N_MEAS];   /* 0..1: the share of the dead zone an onset has opened */
    double noise[REF_N_LEARN], last_v[REF_N_LEARN];   /* measured noise / the model's (1.04 at the model's), last measurement */
    int last_ok[REF_N_LEARN];
    double hw[REF_N_LEARN][AU_BINS], hm[REF_N_LEARN][AU_BINS];
};
struct ref_au {
    struct au_settings s;
    double fx, fy, cx, cy;
    int n;
    struct ref_person p[AU_MAX_PERSONS];
    uint32_t cursor;
    double decay, lo[REF_N_LEARN], width[REF_N_LEARN];
    double perturb;   /* 0, or every measurement moved by uniform noise of +-perturb/2 (conditioning) */
    double perturb_sig; /* every sigma scaled by 1 + perturb_sig (conditioning) */
    uint32_t pseed;
};
struct ref_out {
    double meas[AU_MAX_FACES][AU_N_MEAS], sig[AU_MAX_FACES][AU_N_MEAS], two[AU_MAX_FACES][AU_N_MEAS];
    double w[AU_MAX_FACES][AU_N_CH], conf[AU_MAX_FACES][AU_N_CH], arkit[AU_MAX_FACES][AU_ARKIT_N];
    double head[AU_MAX_FACES][POSE_POINTS][3];
};
void ref_au_open(struct ref_au *r, const struct au_settings *s, const struct pose_camera *cam);
void ref_au_frame(struct ref_au *r, const struct au_face_in *faces, int n, uint64_t t_ns, struct ref_out *out);
#endif
