/* SPDX-License-Identifier: Apache-2.0 */
/* bg_glb.h — a minimal glTF 2.0 binary (.glb) writer for a morph-target face (host tool).
 *
 * One scene, one node, one mesh, one primitive: POSITION + NORMAL (float VEC3), uint16 indices
 * (mode 4, triangles), one target per blendshape with a POSITION delta accessor (float VEC3, min
 * and max set, accessor name = target name), mesh.weights all 0 and mesh.extras.targetNames.
 * Units: glTF says metres, so the mm of the basis are divided by 1000.
 * Container (the glTF 2.0 specification, binary glTF): 12-byte header "glTF", 2, total length; JSON chunk padded with
 * spaces to 4 bytes; BIN chunk padded with zeros. Output goes through a write callback (stb
 * style), so tests write to memory and the tool to a file. */
#ifndef AVB_BG_GLB_H
#define AVB_BG_GLB_H
#include <stddef.h>
#include "blend/blend_basis.h"

typedef int (*bg_write_fn)(void *ctx, const void *data, size_t len);

/* Writes the basis (neutral + dequantised deltas) as .glb. Returns 0, -ENOMEM or the callback's
 * error. */
int bg_glb_write(const struct blend_basis *b, bg_write_fn write, void *ctx);
/* Convenience: to a file. */
int bg_glb_write_file(const struct blend_basis *b, const char *path);
#endif
