/* SPDX-License-Identifier: Apache-2.0 */
/* pv_raster.h — a small software rasteriser for the avatar preview (outside the real-time loop).
 *
 * Draws a triangle mesh (positions in mm, +x subject's left, +y up, +z towards the viewer) into an
 * RGB888 image with a z-buffer and flat or Gouraud (per-vertex Lambert) shading, orthographic
 * projection after an optional yaw/pitch. The open eye and mouth holes of the face topology are
 * filled at init with fans to a per-frame centroid (eyes: sclera with an iris disc; mouth: a
 * dark interior set back 4 mm), so blinks and jaw drops read as such. Float maths is fine here:
 * the preview runs on its own thread or offline, never in the loop.
 * Limits: PV_MAX_VERTS vertices, PV_MAX_TRIS triangles, images up to PV_MAX_PIXELS; all memory
 * comes from the arena at pv_ctx_init. */
#ifndef AVB_PV_RASTER_H
#define AVB_PV_RASTER_H
#include <stdint.h>
#include "core/arena.h"

#define PV_MAX_VERTS 1024
#define PV_MAX_TRIS 2048
#define PV_MAX_PIXELS (1920 * 1080)
#define PV_MAX_HOLES 4

struct pv_image {
    int w, h, stride;        /* stride in bytes */
    uint8_t *rgb;            /* R, G, B per pixel */
};

enum pv_hole_kind { PV_HOLE_EYE, PV_HOLE_MOUTH };

struct pv_ctx {
    int nv, ntri;
    const uint16_t *tri;
    int nholes;
    struct { int kind, n, first; } hole[PV_MAX_HOLES];   /* loop vertices in loop[first .. first+n) */
    uint16_t *loop;
    float *zbuf;             /* PV_MAX_PIXELS */
    float *nrm;              /* nv * 3 */
    float *sx;               /* (nv + PV_MAX_HOLES) * 3: projected x, y, depth */
    float *shade;            /* nv + PV_MAX_HOLES */
    float *vf;               /* nv * 3: positions converted by pv_render_q10 */
    float *albedo;           /* nv * 3: vertex colours (skin; brows after pv_ctx_paint) */
    uint8_t *lip;            /* ntri: 1 = a lip triangle (pv_ctx_paint) */
};

struct pv_view {
    float yaw_deg, pitch_deg;    /* head turn (+yaw shows the subject's left cheek), tilt */
    float mm_per_px;             /* 0: fit this mesh into the viewport (pass a fixed value for video) */
    float cx_mm, cy_mm;          /* mesh point (after rotation) at the viewport centre, if mm_per_px > 0 */
    int flat;                    /* 1: flat shading, 0: Gouraud */
    int cull_back;               /* 1: skip back faces; 0 (default): two-sided, as the lips fold under */
    int show_landmarks;          /* draw the n_lm landmark vertices as dots */
    const int *lm;
    int n_lm;
};

/* Finds the boundary loops of the mesh (the longest is the outline; of the others the lowest is
 * the mouth, the rest eyes). Returns 0, -ENOMEM or -EINVAL (too big, or a non-manifold border). */
int pv_ctx_init(struct pv_ctx *c, struct avb_arena *a, int nv, const uint16_t *tri, int ntri);

/* Paints brows and lips from the 68 iBUG landmarks (lm[k] = vertex) on the neutral mesh, so brow
 * and lip motions read in the preview: brows = within 4.5 mm (xy) of the polylines 17-21 and
 * 22-26, lips = triangles inside the outer lip polygon 48-59. Other landmark counts leave plain skin. */
void pv_ctx_paint(struct pv_ctx *c, const int32_t *neutral_mm_q10, const uint16_t *lm, int n_lm);

/* Image memory from the arena; fills with a grey background. */
int pv_image_init(struct pv_image *im, struct avb_arena *a, int w, int h);
void pv_image_fill(struct pv_image *im, uint8_t r, uint8_t g, uint8_t b);
/* Copies src (clipped) into dst at (x, y). */
void pv_image_blit(struct pv_image *dst, const struct pv_image *src, int x, int y);

/* Renders mesh v_mm (nv * 3 floats) into the viewport (x0, y0, w, h) of im. Returns 0 or -EINVAL. */
int pv_render(struct pv_ctx *c, struct pv_image *im, int x0, int y0, int w, int h, const float *v_mm,
              const struct pv_view *view);
/* The same for a mesh in mm_q10 (the output of blend_eval). */
int pv_render_q10(struct pv_ctx *c, struct pv_image *im, int x0, int y0, int w, int h, const int32_t *v_mm_q10,
                  const struct pv_view *view);
/* A view that fits the mesh v_mm_q10 (e.g. the neutral) into a w x h viewport at this yaw, fixed
 * for every frame rendered with it. */
void pv_view_fit(struct pv_view *view, const struct pv_ctx *c, const int32_t *v_mm_q10, int w, int h, float yaw_deg);
#endif
