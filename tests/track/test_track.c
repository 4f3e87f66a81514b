/* SPDX-License-Identifier: Apache-2.0 */
/* test_track.c — src/track: one-euro filter vs a double reference, step onset and noise figures,
 * the box rule, ids over simulated scenes (sim_faces.c), loss rules, budget, no allocation. */
#include <errno.h>
#include <string.h>
#include "../support/alloc_count.h"
#include "../support/test.h"
#include "../pose/synth.h"
#include "sim_faces.h"
#include "track/track.h"
#include "pose/pose.h"

#define FRAME_NS 33333333ull /* 30 Hz */

/* ---- the double reference of the one-euro filter (Casiez et al. 2012) ---- */
struct euro_ref { double x, dx; int primed; };
static double euro_ref_alpha(double fc, double te) { double r = 2 * M_PI * fc * te; return r / (1 + r); }
static double euro_ref_step(struct euro_ref *f, double mc, double beta, double dc, double x, double te)
{
    if (!f->primed) { f->x = x; f->dx = 0; f->primed = 1; return x; }
    double dx = (x - f->x) / te;
    f->dx += euro_ref_alpha(dc, te) * (dx - f->dx);
    double fc = mc + beta * fabs(f->dx);
    f->x += euro_ref_alpha(fc, te) * (x - f->x);
    return f->x;
}

static struct trk_params tp;

TEST(euro_matches_double)
{
    uint32_t seed = 1;
    struct trk_euro f = { 0, 0, 0 };
    struct euro_ref r = { 0, 0, 0 };
    double worst = 0, te = 2185 / 65536.0;
    double mc = tp.euro.min_cutoff_q16 / 65536.0, beta = tp.euro.beta_q16 / 65536.0, dc = tp.euro.d_cutoff_q16 / 65536.0;
    double x = 300;
    for (int i = 0; i < 2000; i++) {
        x += syn_gauss(&seed) * (i % 200 < 20 ? 4 : 0.4); /* bursts of motion and quiet stretches */
        int32_t xq = (int32_t)lround(x * 65536);
        double a = trk_euro_step(&f, &tp.euro, xq, 2185) / 65536.0;
        double b = euro_ref_step(&r, mc, beta, dc, xq / 65536.0, te);
        if (fabs(a - b) > worst) worst = fabs(a - b);
    }
    NOTE("one-euro fixed vs double: max difference %.5f px over 2000 samples", worst);
    CHECK(worst < 0.01);
}

TEST(euro_step_and_noise)
{
    uint32_t seed = 2;
    /* stationary noise 0.5 px rms for 30 s */
    struct trk_euro f = { 0, 0, 0 };
    double si = 0, so = 0;
    int n = 0;
    for (int i = 0; i < 900; i++) {
        double e = 0.5 * syn_gauss(&seed);
        double y = trk_euro_step(&f, &tp.euro, (int32_t)lround((200 + e) * 65536), 2185) / 65536.0 - 200;
        if (i >= 30) { si += e * e; so += y * y; n++; }
    }
    double factor = sqrt(si / n) / sqrt(so / n);
    /* a 6 px step (an expression onset: mouth corner, brow) from rest, noise-free */
    struct trk_euro g = { 0, 0, 0 };
    int f50 = -1, f90 = -1;
    for (int i = 0; i < 120; i++) {
        double in = i < 60 ? 200 : 206;
        double y = trk_euro_step(&g, &tp.euro, (int32_t)lround(in * 65536), 2185) / 65536.0;
        if (i >= 60 && f50 < 0 && y >= 203) f50 = i - 60;
        if (i >= 60 && f90 < 0 && y >= 205.4) f90 = i - 60;
    }
    NOTE("one-euro defaults: stationary noise reduced %.2fx (0.5 px rms in); 6 px step at 50%% after %d frames, "
         "90%% after %d frames (30 Hz)", factor, f50, f90);
    CHECK(factor >= 3.0);
    CHECK(f50 >= 0 && f50 <= 1);
    CHECK(f90 >= 0 && f90 <= 4);
    /* a plain low-pass with the same stationary cutoff would need far longer: beta is what helps */
    struct trk_euro_params lp = tp.euro;
    lp.beta_q16 = 0;
    struct trk_euro h = { 0, 0, 0 };
    int l90 = -1;
    for (int i = 0; i < 200; i++) {
        double y = trk_euro_step(&h, &lp, (int32_t)lround((i < 60 ? 200 : 206) * 65536.0), 2185) / 65536.0;
        if (i >= 60 && l90 < 0 && y >= 205.4) l90 = i - 60;
    }
    NOTE("same filter with beta = 0: 90%% after %d frames", l90);
    CHECK(l90 > 2 * f90);
}

TEST(box_rule)
{
    /* a shape with exactly the mean shape's extents in the box (100,100)-(300,300) */
    struct lm_px_q8 p[LM_POINTS];
    for (int i = 0; i < LM_POINTS; i++) { p[i].x = 200 * 256; p[i].y = 220 * 256; }
    p[0].x = (int32_t)lround((100 + 200 * 0.029446) * 256);
    p[16].x = (int32_t)lround((100 + 200 * 0.970579) * 256);
    p[19].y = (int32_t)lround((100 + 200 * 0.162732) * 256);
    p[8].y = (int32_t)lround((100 + 200 * 1.069708) * 256);
    struct lm_box b;
    trk_box_from_shape(p, &b);
    CHECK(abs(b.left - 100) <= 1 && abs(b.top - 100) <= 1 && abs(b.right - 300) <= 1 && abs(b.bottom - 300) <= 1);
    NOTE("box %d %d %d %d (want 100 100 300 300)", b.left, b.top, b.right, b.bottom);
    struct lm_box a = { 0, 0, 9, 9 }, c = { 5, 0, 14, 9 }, d = { 20, 20, 29, 29 };
    CHECK_EQ_INT(trk_iou_pct(&a, &a), 100);
    CHECK_EQ_INT(trk_iou_pct(&a, &c), 33); /* 50 / 150 */
    CHECK_EQ_INT(trk_iou_pct(&a, &d), 0);
}

/* One frame of the appliance loop over the simulated scene. */
static void run_frame(struct trk *t, struct sim_scene *s, int frame, int use_depth, int detect_every)
{
    sim_render(s);
    struct avb_depth d = { s->depth, SIM_W, SIM_H, SIM_W };
    const struct avb_depth *dp = use_depth ? &d : NULL;
    trk_begin(t, (uint64_t)frame * FRAME_NS);
    for (int i = 0; i < TRK_MAX_FACES; i++) {
        struct lm_box b;
        struct lm_shape sh;
        if (trk_box(t, i, &b)) continue;
        sim_fit(s, &b, &sh);
        trk_observe(t, i, &sh, dp);
    }
    if (frame % detect_every == 0 && trk_detect_wanted(t)) {
        struct lm_box boxes[SIM_MAX];
        int n = sim_detect(s, boxes, SIM_MAX);
        for (int k = 0; k < n; k++) {
            struct lm_shape sh;
            if (trk_is_new(t, &boxes[k]) && sim_fit(s, &boxes[k], &sh) >= 0) trk_add(t, &boxes[k], &sh, dp);
        }
    }
    trk_end(t);
}

/* Id of the track following sim face k (accepted landmarks' centre within 0.3 IOD), 0 if none. */
static uint32_t id_of(const struct trk *t, const struct sim_scene *s, int k)
{
    for (int i = 0; i < TRK_MAX_FACES; i++) {
        const struct trk_face *f = &t->face[i];
        if (!f->id || f->state != TRK_ACTIVE) continue;
        double cx = (f->raw.q8[36].x + f->raw.q8[45].x) / 512.0, cy = (f->raw.q8[36].y + f->raw.q8[45].y) / 512.0;
        double ex = s->f[k].cx + (pose_canon68_mm[36][0] + pose_canon68_mm[45][0]) / 2 /
                    (pose_canon68_mm[45][0] - pose_canon68_mm[36][0]) * s->f[k].iod_px;
        double ey = s->f[k].cy + (pose_canon68_mm[36][1] + pose_canon68_mm[45][1]) / 2 /
                    (pose_canon68_mm[45][0] - pose_canon68_mm[36][0]) * s->f[k].iod_px;
        if (hypot(cx - ex, cy - ey) < 0.3 * s->f[k].iod_px) return f->id;
    }
    return 0;
}

static struct sim_scene sc;

TEST(four_faces_crossing_paths)
{
    struct trk t;
    CHECK_EQ_INT(trk_init(&t, &tp), 0);
    sim_init(&sc, 42);
    uint32_t first[4] = { 0 };
    int switches = 0, lost = 0, hidden = 0;
    double min_sep = 1e9;
    for (int fr = 0; fr < 240; fr++) {
        double u = fr / 239.0;
        /* two diagonal movers whose paths cross in the middle (face 1 a quarter clip later, so
         * they pass at about a box side), two horizontal movers at the top and bottom in
         * opposite directions whose paths the diagonals cross */
        double u1 = u < 0.25 ? 0 : (u - 0.25) / 0.75;
        sc.f[0] = (struct sim_face){ 1, 80 + 480 * u, 80 + 320 * u, 44, 900 };
        sc.f[1] = (struct sim_face){ 1, 80 + 480 * u1, 400 - 320 * u1, 40, 1000 };
        sc.f[2] = (struct sim_face){ 1, 560 - 480 * u, 60, 34, 1300 };
        sc.f[3] = (struct sim_face){ 1, 80 + 480 * u, 425, 36, 1200 };
        for (int a = 0; a < 4; a++)
            for (int b = a + 1; b < 4; b++) {
                double dsep = hypot(sc.f[a].cx - sc.f[b].cx, sc.f[a].cy - sc.f[b].cy) / (sc.f[a].iod_px / 0.572);
                if (dsep < min_sep) min_sep = dsep;
            }
        run_frame(&t, &sc, fr, 1, 3);
        if (fr < 10) continue;
        for (int k = 0; k < 4; k++) {
            uint32_t id = id_of(&t, &sc, k);
            hidden += sim_hidden(&sc, k);
            if (!first[k]) first[k] = id;
            else if (!id) lost++;
            else if (id != first[k]) switches++;
        }
    }
    NOTE("4 faces, 230 frames: closest approach %.2f box sides, %d face-frames hidden behind a nearer face, "
         "%d id switches, %d face-frames untracked, ids %u %u %u %u",
         min_sep, hidden, switches, lost, first[0], first[1], first[2], first[3]);
    CHECK(first[0] && first[1] && first[2] && first[3]);
    CHECK(first[0] != first[1] && first[2] != first[3] && first[0] != first[2]);
    CHECK_EQ_INT(switches, 0);
    CHECK(lost <= hidden + 6); /* hidden frames plus the re-acquisition of coasting boxes */
    CHECK(min_sep < 1.6); /* the faces really come close */
}

/* B passes behind A: with depth the hidden B coasts and keeps its id when the gap is short. */
static void occluded_crossing(const struct trk_params *p, double speed, uint32_t *id_b_before, uint32_t *id_b_after,
                              int *hidden_frames)
{
    const int use_depth = 1;
    struct trk t;
    trk_init(&t, p);
    sim_init(&sc, 7);
    *id_b_before = *id_b_after = 0;
    *hidden_frames = 0;
    for (int fr = 0; fr < 200; fr++) {
        double xa = 200 + speed * fr, xb = 460 - speed * fr;
        if (xa > 600 || xb < 40) break;
        sc.f[0] = (struct sim_face){ 1, xa, 240, 50, 800 };
        sc.f[1] = (struct sim_face){ 1, xb, 240, 40, 1400 };
        run_frame(&t, &sc, fr, use_depth, 1);
        struct lm_box ba;
        sim_true_box(&sc.f[0], &ba);
        int hid = xb >= ba.left && xb <= ba.right;
        *hidden_frames += hid;
        uint32_t idb = id_of(&t, &sc, 1);
        if (xb > xa + 100 && idb) *id_b_before = idb;
        if (xb < xa - 100 && idb && !*id_b_after) *id_b_after = idb;
    }
}

TEST(occluded_crossing_keeps_id_with_depth)
{
    uint32_t before, after;
    int hidden;
    occluded_crossing(&tp, 12, &before, &after, &hidden);
    NOTE("fast crossing with depth: B hidden %d frames, id %u before, %u after", hidden, before, after);
    CHECK(hidden >= 2 && hidden < tp.lost_frames);
    CHECK(before != 0);
    CHECK_EQ_INT(after, before);
    /* a slow crossing hides B for longer than lost_frames: dropped, found again where it went
     * (at its size and depth) within reid_ms, so re-identification gives it its id back */
    occluded_crossing(&tp, 3, &before, &after, &hidden);
    NOTE("slow crossing with depth: B hidden %d frames (%.1f s), id %u before, %u after", hidden, hidden / 30.0, before, after);
    CHECK(hidden > tp.lost_frames);
    CHECK(hidden / 30.0 * 1000 < tp.reid_ms);
    CHECK(before != 0);
    CHECK_EQ_INT(after, before);
    /* without re-identification it gets a new one */
    struct trk_params p = tp;
    p.reid_ms = 0;
    occluded_crossing(&p, 3, &before, &after, &hidden);
    NOTE("slow crossing, re-identification off: id %u before, %u after", before, after);
    CHECK(before != 0 && after != 0 && after != before);
}

/* Out of the image to the right and back after `away` frames; returns the frame count between the
 * drop and the return. */
static void leave_and_return(const struct trk_params *p, int away, uint32_t *id_first, uint32_t *id_second,
                              int *out_frame, int *dropped_frame)
{
    struct trk t;
    trk_init(&t, p);
    sim_init(&sc, 9);
    *id_first = *id_second = 0;
    *out_frame = *dropped_frame = -1;
    for (int fr = 0; fr < 160 + away; fr++) {
        /* x 320 -> 720, `away` frames at 720, back to 320 */
        double x = fr < 80 ? 320 + 5 * fr : fr < 80 + away ? 720 : 720 - 5 * (fr - 80 - away);
        sc.f[0] = (struct sim_face){ 1, x, 240, 46, 900 };
        run_frame(&t, &sc, fr, 1, 1);
        uint32_t id = id_of(&t, &sc, 0);
        if (fr < 40 && id) *id_first = id;
        if (*out_frame < 0 && x >= SIM_W) *out_frame = fr;
        if (*out_frame >= 0 && *dropped_frame < 0 && trk_count(&t) == 0) *dropped_frame = fr;
        if (fr > 120 + away && id) *id_second = id;
    }
}

TEST(leave_and_reenter)
{
    uint32_t a, b;
    int out, dropped;
    /* back after about 1.1 s (within reid_ms, at the edge where it left): the old id */
    leave_and_return(&tp, 0, &a, &b, &out, &dropped);
    NOTE("face centre left at frame %d, track dropped at frame %d, back after ~1.1 s: ids %u then %u", out, dropped, a, b);
    CHECK(a != 0);
    CHECK(dropped >= 0 && dropped - out <= tp.lost_frames + 1);
    CHECK_EQ_INT(b, a);
    /* away for 3 s (longer than reid_ms): a new id */
    leave_and_return(&tp, 60, &a, &b, &out, &dropped);
    NOTE("away ~3.1 s: ids %u then %u", a, b);
    CHECK(a != 0 && b != 0 && b != a);
    /* re-identification off: a new id even after 1.1 s */
    struct trk_params p = tp;
    p.reid_ms = 0;
    leave_and_return(&p, 0, &a, &b, &out, &dropped);
    NOTE("re-identification off, back after ~1.1 s: ids %u then %u", a, b);
    CHECK(a != 0 && b != 0 && b != a);
}

/* Two faces lost at once and found again: each gets its own id back (nearest lost place), a third
 * face appearing elsewhere gets a new one. */
TEST(reid_two_faces_and_a_stranger)
{
    struct trk t;
    CHECK_EQ_INT(trk_init(&t, &tp), 0);
    sim_init(&sc, 13);
    sc.f[0] = (struct sim_face){ 1, 200, 200, 44, 1000 };
    sc.f[1] = (struct sim_face){ 1, 420, 220, 40, 1200 };
    int fr = 0;
    for (; fr < 10; fr++) run_frame(&t, &sc, fr, 1, 1);
    uint32_t a = id_of(&t, &sc, 0), b = id_of(&t, &sc, 1);
    CHECK(a && b && a != b);
    sc.f[0].on = sc.f[1].on = 0; /* both gone (turned away) for 20 frames */
    for (int k = 0; k < 20; k++, fr++) run_frame(&t, &sc, fr, 1, 1);
    CHECK_EQ_INT(trk_count(&t), 0);
    sc.f[0] = (struct sim_face){ 1, 215, 205, 44, 1010 };  /* back, a little moved */
    sc.f[1] = (struct sim_face){ 1, 405, 215, 41, 1190 };
    sc.f[2] = (struct sim_face){ 1, 320, 400, 42, 1100 };  /* a stranger */
    for (int k = 0; k < 5; k++, fr++) run_frame(&t, &sc, fr, 1, 1);
    uint32_t a2 = id_of(&t, &sc, 0), b2 = id_of(&t, &sc, 1), c2 = id_of(&t, &sc, 2);
    NOTE("ids before %u %u, after %u %u, stranger %u; %u ids given back", a, b, a2, b2, c2, t.reids);
    CHECK_EQ_INT(a2, a);
    CHECK_EQ_INT(b2, b);
    CHECK(c2 != 0 && c2 != a && c2 != b);
    /* the same face at twice the depth (another person further back at that place): not re-identified */
    trk_reset(&t);
    sim_init(&sc, 14);
    sc.f[0] = (struct sim_face){ 1, 300, 240, 44, 900 };
    for (int k = 0; k < 10; k++, fr++) run_frame(&t, &sc, fr, 1, 1);
    uint32_t d = id_of(&t, &sc, 0);
    sc.f[0].on = 0;
    for (int k = 0; k < 10; k++, fr++) run_frame(&t, &sc, fr, 1, 1);
    sc.f[0] = (struct sim_face){ 1, 300, 240, 44, 1300 };
    for (int k = 0; k < 3; k++, fr++) run_frame(&t, &sc, fr, 1, 1);
    uint32_t d2 = id_of(&t, &sc, 0);
    NOTE("same place, 400 mm further: id %u then %u", d, d2);
    CHECK(d && d2 && d2 != d);
}

/* ---- re-identification by appearance: faces rendered with a texture fixed to the face ---- */

static uint8_t app_img[SIM_W * SIM_H];

/* The grey image of one face with landmarks pts: a pattern of 0.25 D cells in the face's own frame
 * (D = eye-centre distance), chosen by `who`, over a plain background. */
static void render_person(const struct lm_shape *sh, uint32_t who)
{
    double lx = 0, ly = 0, rx = 0, ry = 0;
    for (int i = 0; i < 6; i++) {
        lx += sh->q8[36 + i].x / 1536.0; ly += sh->q8[36 + i].y / 1536.0;
        rx += sh->q8[42 + i].x / 1536.0; ry += sh->q8[42 + i].y / 1536.0;
    }
    double ex = rx - lx, ey = ry - ly, d2 = ex * ex + ey * ey, mx = (lx + rx) / 2, my = (ly + ry) / 2;
    for (int y = 0; y < SIM_H; y++)
        for (int x = 0; x < SIM_W; x++) {
            double u = ((x - mx) * ex + (y - my) * ey) / d2, v = (-(x - mx) * ey + (y - my) * ex) / d2;
            uint8_t g = 100;
            if (u > -2.2 && u < 2.2 && v > -1.2 && v < 4.2) {
                uint32_t h = who * 2654435761u ^ (uint32_t)(int)floor(u * 4 + 100) * 40503u ^ (uint32_t)(int)floor(v * 4 + 100) * 9973u;
                h ^= h >> 13;
                h *= 0x5bd1e995u;
                h ^= h >> 15;
                g = (uint8_t)(30 + h % 190);
            }
            app_img[(size_t)y * SIM_W + x] = g;
        }
}

/* One frame of one person (who) at face f: observed or, for a free tracker, added with its
 * signature. Returns the id on it. */
static uint32_t appearance_frame(struct trk *t, const struct sim_face *f, uint32_t who, int frame, q16_t *sim_to)
{
    struct lm_shape sh;
    uint32_t seed = (uint32_t)frame + 7;
    sim_shape(f, &sh, 0.3, &seed);
    render_person(&sh, who);
    const struct avb_grey g = { app_img, SIM_W, SIM_H, SIM_W };
    struct trk_sig sg;
    trk_signature(&g, sh.q8, NULL, 0, &sg);
    if (sim_to) *sim_to = sg.n ? 0 : -1;
    trk_begin(t, (uint64_t)frame * FRAME_NS);
    int slot = -1;
    for (int i = 0; i < TRK_MAX_FACES; i++) if (t->face[i].id) slot = i;
    if (slot >= 0) { if (trk_observe(t, slot, &sh, NULL) == 0) trk_sig_update(t, slot, &sg); }
    else {
        for (int i = 0; i < TRK_LOST_MAX && sim_to; i++)
            if (t->lost[i].id) { q16_t v = trk_sig_similarity(&sg, &t->lost[i].sig); if (v > *sim_to) *sim_to = v; }
        struct lm_box b;
        sim_true_box(f, &b);
        slot = trk_add_sig(t, &b, &sh, NULL, &sg);
    }
    trk_end(t);
    return slot >= 0 && slot < TRK_MAX_FACES ? t->face[slot].id : 0;
}

/* A person lost at one place gets its id back at another (6 box sides away) by appearance; a
 * stranger appearing where the person was lost gets a new id (the place rule alone gives it the
 * lost id: the control); the same person back after reid_sig_ms gets a new one. */
TEST(reid_by_appearance_anywhere_but_not_a_stranger)
{
    static const struct { int sig; const char *what; } mode[2] = { { 1, "signatures" }, { 0, "place rule only" } };
    for (int m = 0; m < 2; m++) {
        struct trk_params p = tp;
        if (!mode[m].sig) p.reid_sig_ms = 0;
        struct trk t;
        CHECK_EQ_INT(trk_init(&t, &p), 0);
        const struct sim_face here = { 1, 200, 200, 44, 1000 }, there = { 1, 470, 300, 44, 1000 };
        int fr = 0;
        uint32_t a = 0, stranger, back, later;
        q16_t s_str = 0, s_back = 0;
        for (; fr < 15; fr++) a = appearance_frame(&t, &here, 1, fr, NULL);
        for (int k = 0; k < 10; k++, fr++) { trk_begin(&t, (uint64_t)fr * FRAME_NS); trk_end(&t); } /* person 1 gone */
        CHECK_EQ_INT(trk_count(&t), 0);
        stranger = appearance_frame(&t, &here, 2, fr++, &s_str);       /* a stranger at the same place */
        for (int k = 0; k < 8; k++, fr++) { trk_begin(&t, (uint64_t)fr * FRAME_NS); trk_end(&t); }
        for (int k = 0; k < 8; k++, fr++) appearance_frame(&t, &here, 2, fr, NULL);
        for (int k = 0; k < 10; k++, fr++) { trk_begin(&t, (uint64_t)fr * FRAME_NS); trk_end(&t); } /* stranger gone */
        back = appearance_frame(&t, &there, 1, fr++, &s_back);            /* person 1, elsewhere */
        NOTE("%s: person 1 id %u; a stranger where it was lost: id %u (best correlation with a lost face %.2f); person 1 back "
             "%.0f px away: id %u (correlation %.2f)",
             mode[m].what, a, stranger, s_str / 65536.0, hypot(there.cx - here.cx, there.cy - here.cy), back, s_back / 65536.0);
        if (mode[m].sig) {
            CHECK(a != 0 && stranger != 0 && stranger != a);
            CHECK_EQ_INT(back, a);
            CHECK(s_back >= p.reid_sig_q16 && s_str < p.reid_sig_q16);
            /* away longer than reid_sig_ms: a new id */
            for (int k = 0; k < 10; k++, fr++) { trk_begin(&t, (uint64_t)fr * FRAME_NS); trk_end(&t); }
            fr += p.reid_sig_ms / 33 + 30;
            later = appearance_frame(&t, &here, 1, fr, NULL);
            NOTE("person 1 back after more than reid_sig_ms: id %u", later);
            CHECK(later != 0 && later != a);
        } else {
            CHECK_EQ_INT(stranger, a); /* the place rule hands the stranger the lost id */
            CHECK(back != a);
        }
    }
}

/* Motion model: at a reversal the velocity restarts from zero, so the next box is off by at most
 * the new move (averaging 6 px/frame with -2 would keep predicting +2, 4 px off); coasting lets
 * the velocity fade. */
TEST(velocity_reversal_and_coasting)
{
    struct trk t;
    CHECK_EQ_INT(trk_init(&t, &tp), 0);
    sim_init(&sc, 16);
    sc.noise_px = 0;
    double x = 200, worst = 0;
    int fr = 0;
    for (; fr < 40; fr++) {
        double v = fr < 20 ? 6 : -2; /* sideways at 6 px/frame, then slowly back */
        x += v;
        sc.f[0] = (struct sim_face){ 1, x, 240, 50, 900 };
        run_frame(&t, &sc, fr, 1, 1);
        if (fr >= 20 && fr < 23) {
            struct lm_box want;
            struct sim_face nx = sc.f[0];
            nx.cx += v;
            sim_true_box(&nx, &want);
            double e = fabs((t.face[0].box.left + t.face[0].box.right) / 2.0 - (want.left + want.right) / 2.0);
            if (e > worst) worst = e;
        }
    }
    NOTE("reversal from +6 to -2 px/frame: predicted box centre off by at most %.1f px in the 3 frames after", worst);
    CHECK(worst <= 2.5);
    int32_t v0 = abs(t.face[0].vel_q8[0]);
    CHECK(v0 > 256);
    trk_begin(&t, (uint64_t)fr * FRAME_NS);
    trk_end(&t); /* not observed: coasts */
    CHECK(abs(t.face[0].vel_q8[0]) <= v0 / 2 + 1);
}

/* Re-anchoring: a track whose landmarks slid off the face (the fit follows its own box, the box
 * stays on the face) is found by comparing with a fresh detection's fit, and takes it. */
TEST(reanchor_fixes_a_slid_fit)
{
    struct trk t;
    CHECK_EQ_INT(trk_init(&t, &tp), 0);
    sim_init(&sc, 15);
    sc.f[0] = (struct sim_face){ 1, 300, 240, 50, 900 };
    int fr = 0;
    for (; fr < 5; fr++) run_frame(&t, &sc, fr, 1, 1);
    uint32_t id = id_of(&t, &sc, 0);
    CHECK(id != 0);
    /* the landmarks slide down by 0.3 IOD (eyes on the cheeks) while the box checks pass */
    struct lm_shape slid, fresh;
    sim_shape(&sc.f[0], &slid, 0.3, &sc.seed);
    for (int i = 0; i < LM_POINTS; i++) slid.q8[i].y += (int32_t)(0.3 * 50 * 256);
    sim_render(&sc);
    struct avb_depth d = { sc.depth, SIM_W, SIM_H, SIM_W };
    trk_begin(&t, (uint64_t)fr * FRAME_NS);
    CHECK_EQ_INT(trk_observe(&t, 0, &slid, &d), 0);
    t.face[0].since_anchor = (uint32_t)tp.reanchor_frames; /* the check is due */
    int slot = trk_reanchor_due(&t);
    CHECK_EQ_INT(slot, 0);
    struct lm_box det, roi;
    sim_true_box(&sc.f[0], &det);
    CHECK_EQ_INT(trk_search_box(&t, 0, &roi), 0);
    CHECK(roi.left <= det.left && roi.top <= det.top && roi.right >= det.right && roi.bottom >= det.bottom);
    sim_fit(&sc, &det, &fresh);
    CHECK_EQ_INT(trk_reanchor(&t, 0, &det, &fresh, &d), 1);
    trk_end(&t);
    NOTE("slid landmarks: drift %.3f IOD measured, re-anchored (%u); id %u kept: %d", t.face[0].drift_q16 / 65536.0,
         t.reanchors, id, t.face[0].id == id);
    CHECK(t.face[0].drift_q16 > tp.reanchor_q16);
    CHECK_EQ_INT(t.face[0].id, id);
    CHECK(fabs(t.face[0].smooth[37].y / 256.0 - fresh.q8[37].y / 256.0) < 1.0); /* smoothing restarted on the fresh fit */
    /* a consistent track is left alone */
    fr++;
    trk_begin(&t, (uint64_t)fr * FRAME_NS);
    sim_fit(&sc, &t.face[0].box, &fresh);
    CHECK_EQ_INT(trk_observe(&t, 0, &fresh, &d), 0);
    struct lm_shape fresh2;
    sim_fit(&sc, &det, &fresh2);
    CHECK_EQ_INT(trk_reanchor(&t, 0, &det, &fresh2, &d), 0);
    CHECK(t.face[0].drift_q16 < tp.reanchor_q16);
    CHECK_EQ_INT(t.reanchors, 1);
    trk_end(&t);
}

TEST(budget_and_max_faces)
{
    struct trk_params p = tp;
    p.max_faces = 2;
    struct trk t;
    CHECK_EQ_INT(trk_init(&t, &p), 0);
    sim_init(&sc, 10);
    sc.f[0] = (struct sim_face){ 1, 120, 200, 40, 900 };
    sc.f[1] = (struct sim_face){ 1, 320, 200, 40, 900 };
    sc.f[2] = (struct sim_face){ 1, 520, 200, 40, 900 };
    CHECK_EQ_INT(trk_detect_wanted(&t), 1);
    run_frame(&t, &sc, 0, 1, 1);
    CHECK_EQ_INT(trk_count(&t), 2);
    CHECK_EQ_INT(trk_detect_wanted(&t), 0); /* full: the detector can be skipped */
    struct lm_shape sh;
    struct lm_box b;
    sim_true_box(&sc.f[2], &b);
    sim_fit(&sc, &b, &sh);
    trk_begin(&t, FRAME_NS);
    CHECK_EQ_INT(trk_add(&t, &b, &sh, NULL), -ENOSPC);
    CHECK_EQ_INT(trk_is_new(&t, &b), 1);
    struct lm_box on_track;
    sim_true_box(&sc.f[0], &on_track);
    on_track.left += 6; on_track.right += 6;  /* a detection a little off a tracked face */
    CHECK_EQ_INT(trk_is_new(&t, &on_track), 0);
    trk_end(&t);
    /* face 0 goes away: its slot frees after lost_frames and face 2 is picked up */
    sc.f[0].on = 0;
    int fr = 2;
    for (; fr < 2 + tp.lost_frames + 2; fr++) run_frame(&t, &sc, fr, 1, 1);
    CHECK_EQ_INT(trk_count(&t), 2);
    CHECK(id_of(&t, &sc, 2) != 0);
    CHECK(id_of(&t, &sc, 1) != 0);
    /* bad settings are refused */
    p.max_faces = TRK_MAX_FACES + 1;
    CHECK_EQ_INT(trk_init(&t, &p), -EINVAL);
    p.max_faces = 0;
    CHECK_EQ_INT(trk_init(&t, &p), -EINVAL);
}

TEST(depth_rejects_and_drops_background)
{
    struct trk t;
    trk_init(&t, &tp);
    sim_init(&sc, 11);
    sim_render(&sc); /* empty scene: wall at 2500 mm */
    struct avb_depth d = { sc.depth, SIM_W, SIM_H, SIM_W };
    struct lm_box b = { 250, 150, 350, 250 };
    struct lm_shape sh;
    CHECK_EQ_INT(sim_fit(&sc, &b, &sh), -1);
    trk_begin(&t, 0);
    CHECK_EQ_INT(trk_add(&t, &b, &sh, &d), -EBADMSG); /* a 57 px IOD at 2.5 m is 270 mm: not a face */
    trk_end(&t);
    /* a tracked face vanishes (turns away): with depth the fit on the wall is bad, dropped */
    sc.f[0] = (struct sim_face){ 1, 300, 240, 50, 900 };
    int fr = 1;
    for (; fr < 10; fr++) run_frame(&t, &sc, fr, 1, 1);
    CHECK_EQ_INT(trk_count(&t), 1);
    sc.f[0].on = 0;
    int gone = -1;
    for (int k = 0; k < 20; k++, fr++) {
        run_frame(&t, &sc, fr, 1, 1);
        if (gone < 0 && trk_count(&t) == 0) gone = k + 1;
        if (k == 0) CHECK(t.face[0].last_bad & TRK_BAD_DEPTH);
    }
    CHECK_EQ_INT(gone, tp.lost_frames);
    /* without depth only confirmation helps: confirm_frames = 10 drops it within 11 frames */
    struct trk_params p = tp;
    p.confirm_frames = 10;
    trk_init(&t, &p);
    sc.f[0].on = 1;
    for (int k = 0; k < 10; k++, fr++) run_frame(&t, &sc, fr, 0, 1);
    CHECK_EQ_INT(trk_count(&t), 1);
    sc.f[0].on = 0;
    gone = -1;
    for (int k = 0; k < 30; k++, fr++) {
        run_frame(&t, &sc, fr, 0, 1);
        if (gone < 0 && trk_count(&t) == 0) gone = k + 1;
    }
    NOTE("no depth, confirm_frames 10: stale track dropped after %d frames", gone);
    CHECK(gone > 0 && gone <= 11);
}

TEST(smoothing_in_tracker_and_no_allocation)
{
    struct trk t;
    trk_init(&t, &tp);
    sim_init(&sc, 12);
    sc.noise_px = 0.5;
    sc.f[0] = (struct sim_face){ 1, 300, 240, 60, 900 };
    sc.f[1] = (struct sim_face){ 1, 120, 240, 40, 1200 };
    double raw2 = 0, sm2 = 0;
    int n = 0;
    alloc_count_arm();
    for (int fr = 0; fr < 150; fr++) {
        run_frame(&t, &sc, fr, 1, 2);
        if (fr < 30) continue;
        for (int i = 0; i < TRK_MAX_FACES; i++) {
            const struct trk_face *f = &t.face[i];
            if (!f->id || fabs(f->raw.q8[30].x / 256.0 - 300) > 40) continue;
            struct lm_shape truth;
            sim_shape(&sc.f[0], &truth, 0, NULL);
            for (int k = 0; k < LM_POINTS; k++) {
                double ex = (f->raw.q8[k].x - truth.q8[k].x) / 256.0, es = (f->smooth[k].x - truth.q8[k].x) / 256.0;
                raw2 += ex * ex;
                sm2 += es * es;
                n++;
            }
        }
    }
    alloc_count_disarm();
    CHECK_EQ_INT(alloc_count_allocations(), 0);
    CHECK(n > 0);
    double factor = sqrt(raw2 / n) / sqrt(sm2 / n);
    NOTE("tracked still face, 0.5 px landmark noise: smoothed landmarks %.2fx less jitter than raw", factor);
    CHECK(factor > 2.5);
}

int main(void)
{
    trk_params_default(&tp);
    RUN(euro_matches_double);
    RUN(euro_step_and_noise);
    RUN(box_rule);
    RUN(four_faces_crossing_paths);
    RUN(occluded_crossing_keeps_id_with_depth);
    RUN(leave_and_reenter);
    RUN(reid_two_faces_and_a_stranger);
    RUN(reanchor_fixes_a_slid_fit);
    RUN(velocity_reversal_and_coasting);
    RUN(reid_by_appearance_anywhere_but_not_a_stranger);
    RUN(budget_and_max_faces);
    RUN(depth_rejects_and_drops_background);
    RUN(smoothing_in_tracker_and_no_allocation);
    return test_summary();
}
