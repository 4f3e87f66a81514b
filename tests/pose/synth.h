/* SPDX-License-Identifier: Apache-2.0 */
/* synth.h — synthetic captures with a known head pose for the pose and track tests and the bench:
 * the canonical MediaPipe mesh (build/mesh/face468.obj, in the pose model frame of pose.h) posed
 * with R, t and projected into a 640x480 pinhole camera; a z-buffered depth map of its surface
 * (Kinect-like noise: Gaussian, rounded to whole mm, random dropouts), occluder patches. */
#ifndef AVB_SYNTH_H
#define AVB_SYNTH_H
#include <stdint.h>
#include "pose/pose.h"

#define SYN_W 640
#define SYN_H 480
#define SYN_MAXV 512
#define SYN_MAXT 1024

struct syn_mesh { int nv, nt; double v[SYN_MAXV][3]; int tri[SYN_MAXT][3]; int lm[POSE_POINTS]; };

/* Loads the mesh in the pose model frame (same centring as pose_canon68). -ENOENT when absent. */
int syn_mesh_load(struct syn_mesh *m, const char *build_dir);
double syn_gauss(uint32_t *seed);
double syn_uniform(uint32_t *seed); /* [0, 1) */
/* Camera points and pixels of n model points. */
void syn_project(const double (*pts)[3], int n, const double r[3][3], const double t[3], const double cam[4],
                 double (*px)[2], double (*xc)[3]);
/* Renders the posed mesh into depth (SYN_W x SYN_H, mm; background_mm where no face, 0 = none). */
void syn_render(uint16_t *depth, const struct syn_mesh *m, const double r[3][3], const double t[3],
                const double cam[4], uint16_t background_mm, double noise_mm, double dropout, uint32_t *seed);
/* A flat occluder (hand) at z mm over [x0, x1) x [y0, y1). */
void syn_occlude(uint16_t *depth, int x0, int y0, int x1, int y1, uint16_t z);
void syn_cam_kinect(double cam[4]);
#endif
