/* SPDX-License-Identifier: Apache-2.0 */
/* sim_faces.h — a simulated scene for the tracker tests: up to 6 faces (the canonical face
 * projected frontally, scaled and moved), a depth map of flat face-sized patches over a wall, a
 * landmark "fitter" that behaves like the ERT (converges to the visible face under a box that
 * overlaps it, otherwise returns a mean-shape-like fit inside the box), and a detector returning
 * the boxes of visible faces. */
#ifndef AVB_SIM_FACES_H
#define AVB_SIM_FACES_H
#include <stdint.h>
#include "track/track.h"

#define SIM_MAX 6
#define SIM_W 640
#define SIM_H 480

struct sim_face { int on; double cx, cy, iod_px, z_mm; };
struct sim_scene {
    struct sim_face f[SIM_MAX];
    uint16_t depth[SIM_W * SIM_H];
    uint32_t seed;
    double noise_px;
};

void sim_init(struct sim_scene *s, uint32_t seed);
void sim_shape(const struct sim_face *f, struct lm_shape *out, double noise_px, uint32_t *seed);
void sim_true_box(const struct sim_face *f, struct lm_box *b);
/* Renders the depth map of the current faces (wall at 2500 mm). */
void sim_render(struct sim_scene *s);
/* The fit under box; returns the index of the face it converged to, or -1 (background). */
int sim_fit(struct sim_scene *s, const struct lm_box *box, struct lm_shape *out);
/* 1 if face i's centre is covered by the box of a nearer face. */
int sim_hidden(const struct sim_scene *s, int i);
/* Boxes of visible faces whose centre is inside the image. */
int sim_detect(const struct sim_scene *s, struct lm_box *boxes, int max);
#endif
