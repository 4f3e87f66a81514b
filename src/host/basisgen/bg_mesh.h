/* SPDX-License-Identifier: Apache-2.0 */
/* bg_mesh.h — the neutral face, decoded at build time from the pinned npm packages (host tool).
 *
 * Sources (docs/blendshapes.md section 1), all read by our own parsers:
 *  - @mediapipe/face_mesh 0.4.1657299874 (Apache-2.0): face_mesh_solution_packed_assets_loader.js
 *    names the byte range of geometry_pipeline_metadata_landmarks.binarypb inside
 *    face_mesh_solution_packed_assets.data; that protobuf holds the canonical mesh (468 x
 *    {x,y,z,u,v} floats, unpacked fixed32 records, and 898 triangles, unpacked varints).
 *  - the same package's face_mesh.js: FACEMESH_TESSELATION, 2556 [a,b] edge pairs, every three a
 *    closed loop = one triangle (852 triangles with the eyes and the mouth open): the deformation
 *    topology.
 *  - @vladmandic/human 3.3.6 (MIT) src/face/facemeshcoords.ts: VTX68, the mesh vertex of each of
 *    the 68 iBUG landmarks = the control points.
 * Units: the canonical mesh is in centimetres; bg_mesh_load_npm scales to millimetres (x10).
 * Axes: +x subject's left, +y up, +z towards the viewer (x is mirror-symmetric). */
#ifndef AVB_BG_MESH_H
#define AVB_BG_MESH_H

#define BG_NV 468            /* MediaPipe canonical face vertices */
#define BG_MAX_TRI 1024
#define BG_NLM 68            /* iBUG 68-point landmarks */

struct bg_mesh {
    int nv;
    double v[BG_NV][3];      /* mm */
    float uv[BG_NV][2];
    int ntri;                /* open topology (FACEMESH_TESSELATION) */
    int tri[BG_MAX_TRI][3];
    int ntri_closed;         /* canonical index buffer (eyes and mouth closed) */
    int tri_closed[BG_MAX_TRI][3];
    int lm[BG_NLM];          /* landmark k -> vertex */
    int mirror[BG_NV];       /* vertex at (-x, y, z) */
};

/* npm_dir is the node_modules folder (build/npm/node_modules). Returns 0 or -errno; errors name
 * the file and what was wrong. Triangles are oriented counter-clockwise seen from +z. */
int bg_mesh_load_npm(const char *npm_dir, struct bg_mesh *m);

/* Writes the open-topology mesh as OBJ (mm), with a header comment naming the sources. */
int bg_mesh_write_obj(const struct bg_mesh *m, const char *path);
/* Writes "k vertex" lines for the 68 control points. */
int bg_mesh_write_lm(const struct bg_mesh *m, const char *path);

/* iBUG mirror partner of landmark k (0<->16, 36<->45, 48<->54, midline points map to themselves). */
int bg_lm_mirror(int k);
#endif
