/* SPDX-License-Identifier: Apache-2.0 */
/* cmd_basis.c — `avatarbox basis`: make the universal blendshape basis offline (docs/blendshapes.md). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "app/commands.h"
#include "basisgen/bg_gen.h"
#include "basisgen/bg_glb.h"
#include "core/paths.h"
#include "blend/blend_basis.h"
#include "blend/blend_eval.h"
#include "core/arena.h"
#include "core/clock.h"
#include "preview/pv_io.h"
#include "preview/pv_raster.h"

static int usage(FILE *f)
{
    fprintf(f, "usage: avatarbox basis [--npm DIR] [--out DIR] [--mesh-out DIR] [--no-png]\n"
               "       avatarbox basis --list [--basis FILE]\n"
               "  --npm DIR       node_modules with the pinned packages (default npm/node_modules of the checkout's build)\n"
               "  --out DIR       writes face.avbs (fixed-point blob), face.glb, png/NAME.png (default build/basis)\n"
               "  --mesh-out DIR  writes the decoded face468.obj and vtx68.txt (default build/mesh)\n"
               "  --list          prints the targets of a basis blob (default basis/face.avbs of the data folder)\n");
    return f == stdout ? 0 : 2;
}

static int mkdir_p(const char *d)
{
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s", d);
    for (char *p = tmp + 1; *p; p++)
        if (*p == '/') { *p = 0; mkdir(tmp, 0755); *p = '/'; }
    if (mkdir(tmp, 0755) && errno != EEXIST) {
        fprintf(stderr, "avatarbox basis: mkdir %s: %s\n", d, strerror(errno));
        return -errno;
    }
    return 0;
}

static int list(const char *given)
{
    static uint8_t mem[4 << 20];
    char path[AVB_PATH_MAX];
    if (avb_path_find(AVB_PATH_BASIS, given, NULL, path, sizeof path, NULL)) return 1;
    struct avb_arena a;
    struct blend_basis b;
    avb_arena_init(&a, "basis list", mem, sizeof mem);
    if (blend_basis_load(&a, path, &b)) return 1;
    printf("%s: %d vertices, %d triangles, %d targets (mm_q10)\n", path, b.n_vertices, b.n_triangles, b.n_targets);
    for (int t = 0; t < b.n_targets; t++)
        printf("%2d %-20s %s%s au=%d\n", t, b.names[t], b.meta[t].set == BLEND_SET_AU ? "AU   " : "ARKit",
               b.meta[t].side == BLEND_SIDE_LEFT ? " left " : b.meta[t].side == BLEND_SIDE_RIGHT ? " right" : "      ",
               b.meta[t].au);
    return 0;
}

/* One PNG per target (front and 3/4 view at full weight) plus the neutral. */
static int write_pngs(const struct blend_basis *b, const char *dir)
{
    static uint8_t mem[24 << 20];
    struct avb_arena a;
    struct pv_ctx c;
    struct pv_image im;
    struct pv_view front, side;
    avb_arena_init(&a, "basis png", mem, sizeof mem);
    const int pw = 240, ph = 280;
    int rc = pv_ctx_init(&c, &a, b->n_vertices, b->triangles, b->n_triangles);
    if (!rc) pv_ctx_paint(&c, b->neutral_mm_q10, b->landmarks, b->n_landmarks);
    if (!rc) rc = pv_image_init(&im, &a, 2 * pw, ph);
    int16_t *w = AVB_ARENA_NEW(&a, int16_t, b->n_targets, "w");
    int32_t *v = AVB_ARENA_NEW(&a, int32_t, b->n_vertices * 3, "v");
    int32_t *scratch = AVB_ARENA_NEW(&a, int32_t, b->n_vertices * 3, "scratch");
    if (rc || !w || !v || !scratch) return rc ? rc : -ENOMEM;
    pv_view_fit(&front, &c, b->neutral_mm_q10, pw, ph, 0);
    pv_view_fit(&side, &c, b->neutral_mm_q10, pw, ph, 35);
    for (int t = -1; t < b->n_targets && !rc; t++) {
        char path[4096];
        memset(w, 0, sizeof(int16_t) * (size_t)b->n_targets);
        if (t >= 0) w[t] = 32767;
        blend_eval_one(b, w, v, scratch);
        pv_image_fill(&im, 60, 64, 72);
        rc = pv_render_q10(&c, &im, 0, 0, pw, ph, v, &front);
        if (!rc) rc = pv_render_q10(&c, &im, pw, 0, pw, ph, v, &side);
        if (snprintf(path, sizeof path, "%s/%s.png", dir, t < 0 ? "neutral" : b->names[t]) >= (int)sizeof path)
            return -ENAMETOOLONG;
        if (!rc) rc = pv_png_write(path, &im);
    }
    return rc;
}

int cmd_basis(int argc, char **argv)
{
    static char npm_checkout[AVB_PATH_MAX];
    snprintf(npm_checkout, sizeof npm_checkout, "%s/npm/node_modules", avb_path_checkout_build()[0] ? avb_path_checkout_build() : "build");
    const char *npm = npm_checkout, *out = "build/basis", *mesh_out = "build/mesh", *blob_path = NULL;
    int png = 1, do_list = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) return usage(stdout);
        else if (!strcmp(a, "--no-png")) png = 0;
        else if (!strcmp(a, "--list")) do_list = 1;
        else if (val && !strcmp(a, "--npm")) { npm = val; i++; }
        else if (val && !strcmp(a, "--out")) { out = val; i++; }
        else if (val && !strcmp(a, "--mesh-out")) { mesh_out = val; i++; }
        else if (val && !strcmp(a, "--basis")) { blob_path = val; i++; }
        else {
            fprintf(stderr, "avatarbox basis: unknown or incomplete option '%s'\n", a);
            return usage(stderr);
        }
    }
    if (do_list) return list(blob_path); /* NULL: the search of core/paths.h */
    static struct bg_mesh m;
    struct bg_result *r = calloc(1, sizeof *r);
    char path[4096];
    void *blob = NULL;
    size_t len = 0;
    int rc = r ? 0 : -ENOMEM;
    if (!rc) rc = mkdir_p(out);
    if (!rc) rc = mkdir_p(mesh_out);
    uint64_t t0 = avb_now_ns();
    if (!rc) rc = bg_mesh_load_npm(npm, &m);
    uint64_t t1 = avb_now_ns();
    if (!rc) rc = bg_generate(&m, r);
    uint64_t t2 = avb_now_ns();
    if (!rc) rc = bg_blob_build(&m, r, &blob, &len);
    if (!rc) { if (snprintf(path, sizeof path, "%s/face468.obj", mesh_out) >= (int)sizeof path) rc = -ENAMETOOLONG; else rc = bg_mesh_write_obj(&m, path); }
    if (!rc) { if (snprintf(path, sizeof path, "%s/vtx68.txt", mesh_out) >= (int)sizeof path) rc = -ENAMETOOLONG; else rc = bg_mesh_write_lm(&m, path); }
    if (!rc) { if (snprintf(path, sizeof path, "%s/face.avbs", out) >= (int)sizeof path) rc = -ENAMETOOLONG; else rc = bg_write_file(path, blob, len); }
    struct blend_basis b;
    if (!rc) rc = blend_basis_parse(blob, len, "generated basis", &b);
    if (!rc) { if (snprintf(path, sizeof path, "%s/face.glb", out) >= (int)sizeof path) rc = -ENAMETOOLONG; else rc = bg_glb_write_file(&b, path); }
    if (!rc && png) {
        snprintf(path, sizeof path, "%s/png", out);
        rc = mkdir_p(path);
        if (!rc) rc = write_pngs(&b, path);
    }
    if (!rc)
        printf("avatarbox basis: %d vertices, %d triangles, %d targets -> %s/face.avbs (%zu bytes), face.glb%s; "
               "decode %.1f ms, generation %.1f ms\n", m.nv, m.ntri, r->nt, out, len, png ? ", png/" : "",
               (double)(t1 - t0) / 1e6, (double)(t2 - t1) / 1e6);
    else
        fprintf(stderr, "avatarbox basis: failed (%s)\n", strerror(-rc));
    free(blob);
    free(r);
    return rc ? 1 : 0;
}
