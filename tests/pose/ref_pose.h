/* SPDX-License-Identifier: Apache-2.0 */
/* ref_pose.h — double-precision reference of src/pose (same algorithm, no fixed point): the lift
 * with median window and occlusion gates, Horn's quaternion Kabsch with a double Jacobi
 * eigen-solver, and the scaled-orthographic + Gauss-Newton PnP. Used by tests and the bench. */
#ifndef AVB_REF_POSE_H
#define AVB_REF_POSE_H
#include "pose/pose.h"

struct ref_pose {
    int method;
    double r[3][3], t[3];       /* mm */
    double yaw, pitch, roll;    /* rad */
    double pt[POSE_POINTS][3];
    unsigned char flags[POSE_POINTS];
    double rms;
};

int ref_kabsch(const double (*model)[3], const double (*meas)[3], const double *w, int n, double r[3][3], double t[3]);
int ref_pnp(const double (*model)[3], const double (*px)[2], const double *w, int n, const double cam[4], int iters,
            double r[3][3], double t[3]);
/* Gauss-Newton from r, t on reprojection (w) and, with meas, depth residuals (wz). */
int ref_gn(const double (*model)[3], const double (*px)[2], const double *w, const double (*meas)[3], const double *wz,
           int n, const double cam[4], int iters, double r[3][3], double t[3]);
void ref_euler(const double r[3][3], double *yaw, double *pitch, double *roll);
/* R = Ry(yaw) Rx(pitch) Rz(roll). */
void ref_rot_from_euler(double yaw, double pitch, double roll, double r[3][3]);
/* The whole stage like pose_estimate (model in mm, landmarks in pixels, cam = fx fy cx cy). */
int ref_estimate(const double (*model)[3], const struct pose_params *p, const double cam[4], const double (*px)[2],
                 const struct avb_depth *d, struct ref_pose *out);
/* Angle between two rotations, radians. */
double ref_rot_angle(const double a[3][3], const double b[3][3]);
#endif
