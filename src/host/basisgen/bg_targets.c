/* SPDX-License-Identifier: Apache-2.0 */
/* bg_targets.c — the control-point displacement table (see bg_targets.h and docs/blendshapes.md).
 *
 * iBUG landmarks (0-based) on the subject's left (+x): jaw 9..16, brow 22 (inner)..26 (outer),
 * nose wing 34, 35, eye 42 (inner corner), 43/44 upper lid, 45 (outer corner), 46/47 lower lid
 * (46 under 44, 47 under 43), mouth outer 52, 53 upper, 54 corner, 55, 56 lower; inner 63 upper,
 * 64 corner, 65 lower. Midline: 8 chin, 27..30 nose bridge, 33 nose tip base, 51/57 outer lips,
 * 62/66 inner lips. Sizes in mm at full intensity. */
#include "basisgen/bg_targets.h"
#include <stdio.h>
#include <string.h>
#include "blend/blend_basis.h"
#include "core/bytes.h"

struct mv {
    signed char lm, to;      /* landmark; to >= 0: move towards landmark `to` by fraction f */
    float f, dx, dy, dz;
};
#define M(l, x, y, z) { (l), -1, 0.0f, (x), (y), (z) }
#define T(l, t, fr) { (l), (t), (fr), 0.0f, 0.0f, 0.0f }

enum { UNI, BI };   /* UNI: written for the left side, mirrored for the right; BI: mirror-completed */

struct shape {
    const char *name;        /* ARKit base name ("mouthSmile" + Left/Right for UNI) */
    int kind, au;            /* au: the FACS unit it realises (FACS numbering) */
    float r_mm;
    const struct mv *mv;
    int n;
};

/* brows */
static const struct mv s_brow_inner_up[] = { M(22, 0, 7, 0.5f), M(23, 0, 5, 0.3f), M(24, 0, 2.5f, 0), M(25, 0, 1, 0) };
static const struct mv s_brow_outer_up[] = { M(26, 0.5f, 6, 0), M(25, 0, 6, 0), M(24, 0, 4, 0), M(23, 0, 2, 0), M(22, 0, 0.5f, 0) };
static const struct mv s_brow_down[] = { M(22, -2.5f, -4, 0.5f), M(23, -1.5f, -4, 0.3f), M(24, -0.5f, -3, 0), M(25, 0, -2, 0),
                                         M(26, 0, -1, 0), M(27, 0, -0.5f, 0), M(43, 0, -0.5f, 0), M(44, 0, -0.4f, 0) };
/* eyes and cheeks */
static const struct mv s_eye_wide[] = { M(43, 0, 2.5f, 0.3f), M(44, 0, 2.5f, 0.3f), M(46, 0, -0.5f, 0), M(47, 0, -0.5f, 0) };
static const struct mv s_eye_squint[] = { M(46, 0, 2, 0.3f), M(47, 0, 2, 0.3f), M(43, 0, -1, 0), M(44, 0, -1, 0) };
/* the lids overlap by 20% of the opening at the control points (the canonical eye is ~5.7 mm
 * open) so that the lid between them and the corners closes too */
static const struct mv s_eye_blink[] = { T(43, 47, 1.0f), T(44, 46, 1.0f), T(46, 44, 0.2f), T(47, 43, 0.2f) };
static const struct mv s_cheek_squint[] = { M(46, 0, 1.5f, 0.5f), M(47, 0, 1.2f, 0.5f), M(45, 0.5f, 1, 0), M(14, 0.5f, 2.5f, 1.5f),
                                            M(15, 0, 1.5f, 1), M(13, 0, 1.5f, 1) };
static const struct mv s_nose_sneer[] = { M(35, 0.3f, 3, 0), M(34, 0, 2, 0), M(33, 0, 0.5f, 0), M(22, -1, -2.5f, 0), M(27, 0, -1, 0),
                                          M(52, 0, 1.5f, 0), M(53, 0, 1, 0), M(47, 0, 1, 0), M(46, 0, 0.5f, 0) };
/* mouth, unilateral */
static const struct mv s_upper_up[] = { M(52, 0, 3.5f, 0.5f), M(53, 0.3f, 2.5f, 0.3f), M(63, 0, 3, 0), M(51, 0, 1.5f, 0.3f),
                                        M(62, 0, 1.5f, 0), M(35, 0, 1, 0), M(54, 0, 0.5f, 0), M(34, 0, 0.5f, 0) };
static const struct mv s_smile[] = { M(54, 6.5f, 6, -3), M(64, 6, 6, -3), M(53, 3, 3, -1), M(63, 2.5f, 2.5f, -1),
                                     M(55, 3.5f, 4, -1), M(65, 2.5f, 3, -1), M(52, 1, 1, 0), M(56, 1, 1.5f, 0),
                                     M(12, 1, 1, 0.5f), M(13, 0.5f, 1.5f, 1), M(46, 0, 0.5f, 0), M(47, 0, 0.3f, 0) };
static const struct mv s_dimple[] = { M(54, 2, 0, -3.5f), M(64, 2, 0, -3.5f), M(53, 1, 0, -1.5f), M(55, 1, 0, -1.5f),
                                      M(63, 1, 0, -1), M(65, 1, 0, -1) };
static const struct mv s_frown[] = { M(54, 1, -4, -0.5f), M(64, 1, -4, -0.5f), M(55, 0.5f, -2, 0), M(65, 0.5f, -2, 0),
                                     M(53, 0, -2, 0), M(63, 0, -2, 0), M(56, 0, -1, 0), M(52, 0, -0.8f, 0) };
static const struct mv s_lower_down[] = { M(56, 0.5f, -3.5f, 0.5f), M(65, 0.3f, -3.5f, 0), M(55, 0.3f, -2.5f, 0.3f),
                                          M(57, 0, -2, 0.3f), M(66, 0, -2, 0) };
static const struct mv s_stretch[] = { M(54, 5, -1, -1.5f), M(64, 5, -1, -1.5f), M(53, 2.5f, -0.5f, -0.5f), M(55, 2.5f, -1, -0.5f),
                                       M(63, 1.5f, 0, 0), M(65, 1.5f, -0.5f, 0), M(12, 1, -0.5f, 0) };
/* inner lips meet (the canonical mouth is ~5.5 mm open), the red parts flatten backwards */
static const struct mv s_press[] = { M(63, 0, -2.5f, -0.5f), M(65, 0, 2.5f, -0.5f), M(62, 0, -1.25f, -0.25f), M(66, 0, 1.25f, -0.25f),
                                     M(53, 0, -1, -0.5f), M(55, 0, 1, -0.5f), M(52, 0, -1, -0.5f), M(56, 0, 1, -0.5f),
                                     M(51, 0, -0.5f, -0.25f), M(57, 0, 0.5f, -0.25f) };
/* the whole jaw slides towards the subject's left */
static const struct mv s_jaw_side[] = { M(3, 1.5f, 0, 0), M(4, 3, 0, 0), M(5, 4.5f, 0, 0), M(6, 5, 0, 0), M(7, 5, 0, 0), M(8, 5, 0, 0),
                                        M(9, 5, 0, 0), M(10, 5, 0, 0), M(11, 4.5f, 0, 0), M(12, 3, 0, 0), M(13, 1.5f, 0, 0),
                                        M(55, 4.5f, 0, 0), M(56, 4.5f, 0, 0), M(57, 4.5f, 0, 0), M(58, 4.5f, 0, 0), M(59, 4.5f, 0, 0),
                                        M(65, 4.5f, 0, 0), M(66, 4.5f, 0, 0), M(67, 4.5f, 0, 0),
                                        M(48, 2.5f, 0, 0), M(54, 2.5f, 0, 0), M(60, 2.5f, 0, 0), M(64, 2.5f, 0, 0) };
/* mouth and jaw, bilateral (left half + midline) */
static const struct mv s_shrug_lower[] = { M(57, 0, 2.5f, 1.5f), M(56, 0, 2, 1), M(66, 0, 2, 0.5f), M(65, 0, 1.5f, 0.5f),
                                           M(8, 0, 2.5f, 1.5f), M(9, 0, 1.5f, 1), M(55, 0, 1, 0.5f) };
static const struct mv s_shrug_upper[] = { M(51, 0, 2, 0.5f), M(52, 0, 1.5f, 0.5f), M(62, 0, 1.5f, 0), M(63, 0, 1, 0) };
static const struct mv s_pucker[] = { M(54, -5, 0, 4), M(64, -4, 0, 3.5f), M(53, -2.5f, 0, 5), M(55, -2.5f, 0, 5), M(52, -1, 0, 5),
                                      M(56, -1, 0, 5), M(51, 0, 0, 5.5f), M(57, 0, 0, 5.5f), M(62, 0, 0, 4.5f), M(66, 0, 0, 4.5f),
                                      M(63, -2, 0, 4), M(65, -2, 0, 4) };
static const struct mv s_funnel[] = { M(54, -3, 0, 3), M(64, -3, 0, 3), M(51, 0, 1.5f, 4), M(62, 0, 1.5f, 3.5f), M(57, 0, -2, 4),
                                      M(66, 0, -2.5f, 3.5f), M(52, -1, 1, 4), M(53, -1.5f, 0.5f, 3.5f), M(55, -1.5f, -1, 3.5f),
                                      M(56, -1, -1.5f, 4), M(63, -1, 1, 3.5f), M(65, -1, -1.5f, 3.5f) };
static const struct mv s_roll_lower[] = { M(57, 0, 2, -3), M(56, 0, 1.5f, -2.5f), M(55, 0, 0.5f, -1.5f), M(66, 0, 1.5f, -3),
                                          M(65, 0, 1, -2.5f) };
static const struct mv s_roll_upper[] = { M(51, 0, -2, -3), M(52, 0, -1.5f, -2.5f), M(53, 0, -0.5f, -1.5f), M(62, 0, -1.5f, -3),
                                          M(63, 0, -1, -2.5f) };
/* jaw drop: a rotation about the condyles, so the chin moves most, down and slightly back */
static const struct mv s_jaw_open[] = { M(8, 0, -12, -2), M(9, 0, -11, -2), M(10, 0, -9, -1.5f), M(11, 0, -6, -1), M(12, 0, -3, -0.5f),
                                        M(13, 0, -1, 0), M(57, 0, -11, -1.5f), M(56, 0, -10.5f, -1.5f), M(55, 0, -8, -1),
                                        M(66, 0, -10.5f, -1.5f), M(65, 0, -9.5f, -1.2f), M(54, -0.5f, -4, -0.5f), M(64, -0.5f, -4.5f, -0.5f) };
/* a corrective for jawOpen (ARKit semantics): alone it pushes the lower lip into the upper one */
static const struct mv s_mouth_close[] = { M(57, 0, 8, 0.5f), M(56, 0, 7.5f, 0.5f), M(55, 0, 6, 0.3f), M(66, 0, 8, 0), M(65, 0, 7, 0),
                                           M(62, 0, -1.5f, 0), M(63, 0, -1, 0), M(51, 0, -1, 0), M(52, 0, -0.8f, 0),
                                           M(64, 0, 2, 0), M(54, 0, 2, 0) };
static const struct mv s_jaw_forward[] = { M(8, 0, 0, 5.5f), M(9, 0, 0, 5), M(10, 0, 0, 5), M(11, 0, 0, 4.5f), M(12, 0, 0, 3),
                                           M(13, 0, 0, 1.5f), M(57, 0, 0, 4.5f), M(56, 0, 0, 4.5f), M(55, 0, 0, 4),
                                           M(66, 0, 0, 4.5f), M(65, 0, 0, 4), M(54, 0, 0, 2), M(64, 0, 0, 2) };
static const struct mv s_cheek_puff[] = { M(12, 3, 0, 2), M(13, 3.5f, 0, 2.5f), M(14, 2.5f, 0, 1.5f), M(11, 1.5f, 0, 1),
                                          M(54, 1, 0, 0.5f), M(64, 1, 0, 0.5f), M(51, 0, 0, 1.5f), M(57, 0, 0, 1.5f),
                                          M(52, 0, 0, 1.2f), M(56, 0, 0, 1.2f) };
/* FACS-only units (no ARKit shape) */
static const struct mv s_au23[] = { M(51, 0, -1, -0.8f), M(57, 0, 1, -0.8f), M(52, 0, -0.8f, -0.6f), M(56, 0, 0.8f, -0.6f),
                                    M(53, -0.5f, -0.5f, -0.3f), M(55, -0.5f, 0.5f, -0.3f), M(54, -1.5f, 0, 0), M(64, -1.5f, 0, 0) };
static const struct mv s_au25[] = { M(57, 0, -3, 0), M(56, 0, -2.5f, 0), M(55, 0, -1.5f, 0), M(66, 0, -3, 0), M(65, 0, -2.5f, 0),
                                    M(51, 0, 1, 0), M(62, 0, 1, 0), M(63, 0, 0.8f, 0), M(52, 0, 0.8f, 0) };

#define N(a) a, (int)AVB_COUNTOF(a)
/* The ARKit shapes driven by the AU table (Apple's ARKit blendshape names and their usual FACS
 * correspondence, docs/blendshapes.md section 2); eyeLook*, mouthLeft/Right and tongueOut have no
 * AU and are left out. */
static const struct shape arkit[] = {
    { "browInnerUp", BI, 1, 30, N(s_brow_inner_up) },
    { "browOuterUp", UNI, 2, 30, N(s_brow_outer_up) },
    { "browDown", UNI, 4, 30, N(s_brow_down) },
    { "eyeWide", UNI, 5, 12, N(s_eye_wide) },
    { "cheekSquint", UNI, 6, 30, N(s_cheek_squint) },
    { "eyeSquint", UNI, 7, 12, N(s_eye_squint) },
    { "noseSneer", UNI, 9, 20, N(s_nose_sneer) },
    { "mouthUpperUp", UNI, 10, 22, N(s_upper_up) },
    { "mouthSmile", UNI, 12, 30, N(s_smile) },
    { "mouthDimple", UNI, 14, 22, N(s_dimple) },
    { "mouthFrown", UNI, 15, 25, N(s_frown) },
    { "mouthLowerDown", UNI, 16, 22, N(s_lower_down) },
    { "mouthShrugLower", BI, 17, 30, N(s_shrug_lower) },
    { "mouthShrugUpper", BI, 17, 22, N(s_shrug_upper) },
    { "mouthPucker", BI, 18, 25, N(s_pucker) },
    { "mouthStretch", UNI, 20, 25, N(s_stretch) },
    { "mouthFunnel", BI, 22, 25, N(s_funnel) },
    { "mouthPress", UNI, 24, 20, N(s_press) },
    { "jawOpen", BI, 26, 60, N(s_jaw_open) },
    { "mouthClose", BI, 8, 25, N(s_mouth_close) },
    { "mouthRollLower", BI, 28, 20, N(s_roll_lower) },
    { "mouthRollUpper", BI, 28, 20, N(s_roll_upper) },
    { "jawForward", BI, 29, 60, N(s_jaw_forward) },
    { "jaw", UNI, 30, 60, N(s_jaw_side) },
    { "cheekPuff", BI, 34, 35, N(s_cheek_puff) },
    { "eyeBlink", UNI, 45, 12, N(s_eye_blink) },
};

/* The FACS AU set: OpenFace 2.0's 17 intensity units (the AU list OpenFace 2.0 publishes), so the basis
 * covers what an AU estimator of that kind outputs. Each is the sum of its ARKit shapes. */
static const struct au_def {
    int au;
    const char *shape;               /* ARKit base name, or NULL: own list */
    const struct mv *mv;
    int n;
    float r_mm;
} aus[] = {
    { 1, "browInnerUp", NULL, 0, 0 }, { 2, "browOuterUp", NULL, 0, 0 }, { 4, "browDown", NULL, 0, 0 },
    { 5, "eyeWide", NULL, 0, 0 }, { 6, "cheekSquint", NULL, 0, 0 }, { 7, "eyeSquint", NULL, 0, 0 },
    { 9, "noseSneer", NULL, 0, 0 }, { 10, "mouthUpperUp", NULL, 0, 0 }, { 12, "mouthSmile", NULL, 0, 0 },
    { 14, "mouthDimple", NULL, 0, 0 }, { 15, "mouthFrown", NULL, 0, 0 }, { 17, "mouthShrugLower", NULL, 0, 0 },
    { 20, "mouthStretch", NULL, 0, 0 }, { 23, NULL, N(s_au23), 20 }, { 25, NULL, N(s_au25), 25 },
    { 26, "jawOpen", NULL, 0, 0 }, { 45, "eyeBlink", NULL, 0, 0 },
};

/* Adds the moves (mirrored when mirror != 0) to d. */
static void apply(const struct bg_mesh *m, const struct mv *mv, int n, int mirror, double (*d)[3])
{
    for (int i = 0; i < n; i++) {
        int lm = mirror ? bg_lm_mirror(mv[i].lm) : mv[i].lm;
        double x = mirror ? -mv[i].dx : mv[i].dx;
        double v[3] = { x, mv[i].dy, mv[i].dz };
        if (mv[i].to >= 0) {
            int to = mirror ? bg_lm_mirror(mv[i].to) : mv[i].to;
            for (int k = 0; k < 3; k++) v[k] = mv[i].f * (m->v[m->lm[to]][k] - m->v[m->lm[lm]][k]);
        }
        for (int k = 0; k < 3; k++) d[lm][k] += v[k];
    }
}

/* A bilateral list: the moves as written plus the mirror of every move off the midline. */
static void apply_bi(const struct bg_mesh *m, const struct mv *mv, int n, double (*d)[3])
{
    for (int i = 0; i < n; i++) {
        struct mv one = mv[i];
        if (bg_lm_mirror(one.lm) == one.lm) {
            one.dx = 0;      /* a midline point of a symmetric shape cannot move sideways */
            apply(m, &one, 1, 0, d);
        } else {
            apply(m, &one, 1, 0, d);
            apply(m, &one, 1, 1, d);
        }
    }
}

static const struct shape *find_shape(const char *name)
{
    for (size_t i = 0; i < AVB_COUNTOF(arkit); i++)
        if (!strcmp(arkit[i].name, name)) return &arkit[i];
    return NULL;
}

static void add_shape(const struct bg_mesh *m, const struct shape *s, int side, double (*d)[3])
{
    if (s->kind == BI) apply_bi(m, s->mv, s->n, d);
    else apply(m, s->mv, s->n, side == BLEND_SIDE_RIGHT, d);
}

int bg_targets_build(const struct bg_mesh *m, struct bg_target *t)
{
    int n = 0;
    for (size_t i = 0; i < AVB_COUNTOF(aus) && n < BG_MAX_TARGETS; i++, n++) {
        struct bg_target *o = &t[n];
        memset(o, 0, sizeof *o);
        snprintf(o->name, sizeof o->name, "AU%d", aus[i].au);
        o->set = BLEND_SET_AU;
        o->side = BLEND_SIDE_BOTH;
        o->au = aus[i].au;
        o->mirror_of = n;
        if (aus[i].shape) {
            const struct shape *s = find_shape(aus[i].shape);
            o->r_mm = s->r_mm;
            if (s->kind == BI) {
                add_shape(m, s, BLEND_SIDE_BOTH, o->d);
            } else {
                add_shape(m, s, BLEND_SIDE_LEFT, o->d);
                add_shape(m, s, BLEND_SIDE_RIGHT, o->d);
            }
        } else {
            o->r_mm = aus[i].r_mm;
            apply_bi(m, aus[i].mv, aus[i].n, o->d);
        }
    }
    for (size_t i = 0; i < AVB_COUNTOF(arkit); i++) {
        const struct shape *s = &arkit[i];
        int sides = s->kind == BI ? 1 : 2;
        for (int k = 0; k < sides && n < BG_MAX_TARGETS; k++, n++) {
            struct bg_target *o = &t[n];
            memset(o, 0, sizeof *o);
            o->side = s->kind == BI ? BLEND_SIDE_BOTH : k == 0 ? BLEND_SIDE_LEFT : BLEND_SIDE_RIGHT;
            snprintf(o->name, sizeof o->name, "%s%s", s->name,
                     o->side == BLEND_SIDE_LEFT ? "Left" : o->side == BLEND_SIDE_RIGHT ? "Right" : "");
            o->set = BLEND_SET_ARKIT;
            o->au = s->au;
            o->r_mm = s->r_mm;
            o->mirror_of = s->kind == BI ? n : k == 0 ? n + 1 : n - 1;
            add_shape(m, s, o->side, o->d);
        }
    }
    return n;
}
