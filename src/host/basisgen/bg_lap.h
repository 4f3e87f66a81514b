/* SPDX-License-Identifier: Apache-2.0 */
/* bg_lap.h — AOI-constrained cotangent-Laplacian deformation (Jiang Na et al. 2017), host tool.
 *
 * Given control vertices C with displacements d_c (the 68 landmark vertices; a zero d pins one),
 * find the displacement u of every vertex:
 *   delta_i = min(g_i / r, 1), g_i = geodesic distance (Dijkstra over mesh edges, mm) from vertex
 *           i to the nearest control vertex that moves, r = the target's radius of influence;
 *   L0      = the normalised cotangent Laplacian of the neutral, (L0 u)_i = u_i - sum_j p_ij u_j,
 *           p_ij = w_ij / sum_j w_ij, w_ij = (cot a_ij + cot b_ij) / 2 clamped to >= 1e-3
 *           (obtuse triangles give negative cotangents) and averaged with the weight of the
 *           mirrored edge, so mirror-symmetric edits give mirror-symmetric results (the
 *           tesselation has 3 flipped diagonals);
 *   L'      = I (a vertex at delta 1 is anchored: its displacement is pulled to 0);
 *   L       = D L' + (I - D) L0, D = diag(delta).
 * Then u minimises ||L u||^2 with u_c = d_c held exactly (hard constraints, eliminated), i.e.
 *   (L_F^T L_F) u_F = -L_F^T L_C d_C, solved with our own dense Cholesky (n_F ~ 400; no CHOLMOD).
 * Zero displacements give u = 0 exactly (the right-hand side is 0). In the delta form the
 * differential coordinates of the neutral (L v0) and the anchors (v0) cancel, so the neutral's
 * details are kept where delta is small and positions where it is 1. */
#ifndef AVB_BG_LAP_H
#define AVB_BG_LAP_H
#include "basisgen/bg_mesh.h"

#define BG_MAX_NBR 16

struct bg_lap {
    int nv;
    int nn[BG_NV];
    int nbr[BG_NV][BG_MAX_NBR];
    double p[BG_NV][BG_MAX_NBR];      /* row-normalised cotangent weights */
    double len[BG_NV][BG_MAX_NBR];    /* edge lengths, mm */
    double *m;                        /* n_free^2 normal matrix (heap, host tool) */
};

/* Builds the symmetrised weights. Returns 0, -ENOMEM or -EINVAL (a vertex of degree > 16). */
int bg_lap_init(struct bg_lap *L, const struct bg_mesh *m);
void bg_lap_free(struct bg_lap *L);

/* ctrl[nc] vertex indices (distinct), d[nc] their displacements (mm), r_mm > 0.
 * u[nv] receives the displacement of every vertex; delta[nv] (may be NULL) the AOI weights.
 * Returns 0, -EINVAL (bad input) or -EDOM (matrix not positive definite). */
int bg_lap_solve(struct bg_lap *L, const int *ctrl, int nc, const double (*d)[3], double r_mm,
                 double (*u)[3], double *delta);

/* Dense Cholesky A = G G^T in place (lower triangle of the n x n row-major a), then solves
 * A x = b for nrhs right-hand sides stored as b[i * nrhs + k]. Returns 0 or -EDOM. */
int bg_cholesky(double *a, int n);
void bg_cholesky_solve(const double *g, int n, double *b, int nrhs);
#endif
