/* SPDX-License-Identifier: Apache-2.0 */
/* bg_gen.h — the offline basis generator: mesh + target table -> Laplacian solves -> blob (host tool).
 *
 * bg_generate solves every target of bg_targets_build (one dense Cholesky each, ~10 ms) and keeps
 * the double displacements; bg_blob_build quantises them to the mm_q10 blob of blend_basis.h
 * (-ERANGE, logged with the target and vertex, if a delta leaves +/-32 mm). */
#ifndef AVB_BG_GEN_H
#define AVB_BG_GEN_H
#include <stddef.h>
#include "basisgen/bg_mesh.h"
#include "basisgen/bg_targets.h"

struct bg_result {
    int nt;
    struct bg_target t[BG_MAX_TARGETS];
    double u[BG_MAX_TARGETS][BG_NV][3];      /* displacement, mm */
    double delta[BG_MAX_TARGETS][BG_NV];     /* AOI weight: 0 at a moving control point, 1 outside */
};

/* Returns 0 or a negative errno. r is large (~1 MB): allocate it on the heap. */
int bg_generate(const struct bg_mesh *m, struct bg_result *r);

/* Builds the blob in malloc'd memory (*blob, *len; free() it). */
int bg_blob_build(const struct bg_mesh *m, const struct bg_result *r, void **blob, size_t *len);

/* Writes len bytes to path (atomically: path.tmp then rename). */
int bg_write_file(const char *path, const void *data, size_t len);
#endif
