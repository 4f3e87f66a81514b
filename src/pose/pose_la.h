/* SPDX-License-Identifier: Apache-2.0 */
/* pose_la.h — the small fixed-point linear algebra behind pose (internal to src/pose).
 *
 * pla_solve: x = A^-1 b * 2^shift for a symmetric positive (semi)definite int64 A, n <= 6. The
 *   unknowns are equilibrated by powers of two (A'_ii in [1, 4) in Q24), a relative damping of
 *   2^-20 is added to the diagonal, then Cholesky in Q24 and two triangular solves with a common
 *   power-of-two scale on b. Raw scales of A and b are the caller's: with A in Q24 px^2/rad^2 and
 *   b in Q20 px^2/rad, the raw ratio b/A is the value times 2^-4, so shift 28 gives x in Q24.
 *   -ERANGE: an unknown is not constrained (A_ii <= 0) or the result does not fit.
 * pla_jacobi4: eigenvectors of a symmetric 4x4 Q28 matrix by cyclic Jacobi rotations; angles from
 *   q16_atan2 (|theta| <= pi/4), sin/cos from q30_sincos; at most POSE_JACOBI_SWEEPS sweeps, ends
 *   early when no rotation of a sweep has a non-zero q16 angle. a ends (nearly) diagonal.
 * pla_quat_to_r: unit quaternion (w, x, y, z), Q30, to a rotation matrix, Q30. */
#ifndef AVB_POSE_LA_H
#define AVB_POSE_LA_H
#include <stdint.h>
#include "core/fixed.h"

#define PLA_MAX_N 6

int pla_solve(int n, const int64_t *a, const int64_t *b, int shift, int64_t *x);
void pla_jacobi4(int32_t a[4][4], q30_t v[4][4]);
/* Normalises q in place (Q30); -ERANGE for a zero vector. */
int pla_quat_normalise(q30_t q[4]);
void pla_quat_to_r(const q30_t q[4], q30_t r[3][3]);
/* v * 2^s rounded, s of either sign; saturates to +-2^62 instead of overflowing. */
int64_t pla_shl(int64_t v, int s);
/* Index of the highest set bit of |v| (v != 0). */
int pla_log2(int64_t v);
#endif
