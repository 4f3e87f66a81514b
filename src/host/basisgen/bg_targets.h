/* SPDX-License-Identifier: Apache-2.0 */
/* bg_targets.h — the FACS-informed control-point displacements of every basis target (host tool).
 *
 * Each ARKit shape is a short list of landmark moves (iBUG index, dx, dy, dz in mm, or a move
 * "towards landmark k by a fraction" for lids that close). Unilateral shapes are written for the
 * subject's left (+x) and mirrored (landmark mirror map, dx negated) for the right; bilateral
 * ones list the left half and the midline, the right half is mirrored. Each FACS AU target is
 * the sum of the ARKit shapes that realise it (AU12 = mouthSmileLeft + mouthSmileRight), or its
 * own list when ARKit has none (AU23, AU25). Landmarks not listed are pinned (d = 0).
 * The motions and their sizes follow the FACS manual's appearance changes (Ekman & Friesen
 * 1978/2002) at about full (E) intensity on this 177-mm-tall face; docs/blendshapes.md has the table. */
#ifndef AVB_BG_TARGETS_H
#define AVB_BG_TARGETS_H
#include "basisgen/bg_mesh.h"

#define BG_MAX_TARGETS 64

struct bg_target {
    char name[32];
    int set, side, au;       /* enum blend_set / blend_side, FACS AU number or 0 */
    double r_mm;             /* radius of the area of influence */
    double d[BG_NLM][3];     /* displacement of each landmark's vertex, mm */
    int mirror_of;           /* index of the mirror target (L <-> R, self for bilateral), -1 none */
};

/* Fills t[] (up to BG_MAX_TARGETS) for mesh m; returns the number of targets. The AU set comes
 * first (AU1 .. AU45), then the ARKit set. */
int bg_targets_build(const struct bg_mesh *m, struct bg_target *t);
#endif
