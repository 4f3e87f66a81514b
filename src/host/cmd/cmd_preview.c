/* SPDX-License-Identifier: Apache-2.0 */
/* cmd_preview.c — `avatarbox preview`: play a weight schedule on the avatar, offline, to an MJPG .avi,
 * a few PNG frames and/or a framebuffer. Not the real-time loop, but it uses the loop's code:
 * blend_sched_sample -> blend_eval_faces (fixed point) -> pv_render. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "app/commands.h"
#include "core/paths.h"
#include "blend/blend_basis.h"
#include "blend/blend_eval.h"
#include "blend/blend_sched.h"
#include "core/arena.h"
#include "core/cli.h"
#include "host/cmd/cmd_panel.h"
#include "preview/pv_fb.h"
#include "preview/pv_io.h"
#include "preview/pv_video.h"
#include "preview/pv_raster.h"

static int usage(FILE *f)
{
    fprintf(f, "usage: avatarbox preview (--schedule FILE | --demo) [options]\n"
               "  --basis FILE        basis blob (default basis/face.avbs of the data folder, docs/install.md)\n"
               "  --out FILE.avi      MJPG video (default demo.avi in the working directory; '-' for none)\n"
               "  --png-dir DIR       PNG frames (default: the video name without .avi + _png)\n"
               "  --png-every N       every Nth frame as PNG (default: one per second)\n"
               "  --size WxH          size of one face panel (default 320x360)\n"
               "  --beside FILE.ppm   a camera image (binary PPM) shown left of the faces\n"
               "  --yaw DEG           head turn of the view (default 0)\n"
               "  --fb DEV            also show every frame on a framebuffer (e.g. /dev/fb0)\n"
               "  --fb-geometry WxHxBPP  treat --fb as a regular file with this fake geometry\n"
               "The schedule format is in src/blend/blend_sched.h and docs/blendshapes.md.\n");
    return f == stdout ? 0 : 2;
}

struct opts {
    const char *sched, *png_dir, *beside;
    int demo, png_every;
    struct cmd_panel_opts pan;
    float yaw;
};

static const struct avb_cli_opt opts_tab[] = {
    CMD_PANEL_OPTS(struct opts, pan),
    AVB_CLI_SET(struct opts, demo, "--demo", 1),
    AVB_CLI_STR(struct opts, sched, "--schedule"),
    AVB_CLI_STR(struct opts, png_dir, "--png-dir"),
    AVB_CLI_STR(struct opts, beside, "--beside"),
    AVB_CLI_FLOAT(struct opts, yaw, "--yaw", -90, 90),
    AVB_CLI_INT(struct opts, png_every, "--png-every", 1, 1000000),
    { 0 },
};

static int parse(struct opts *o, int argc, char **argv)
{
    if (avb_cli_parse("preview", opts_tab, o, argc, argv)) return -EINVAL;
    if (!o->demo == !o->sched) { fprintf(stderr, "avatarbox preview: give exactly one of --schedule FILE and --demo\n"); return -EINVAL; }
    return 0;
}

int cmd_preview(int argc, char **argv)
{
    for (int i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) return usage(stdout);
    struct opts o = { .pan = CMD_PANEL_DEFAULTS };
    o.pan.out = "demo.avi";
    if (parse(&o, argc, argv)) return usage(stderr);
    static uint8_t mem[48 << 20];
    static struct blend_sched s;
    struct avb_arena a;
    struct blend_basis b;
    struct blend_eval e;
    struct pv_ctx c;
    struct pv_image im, cam = { 0 };
    struct pv_view view;
    struct pv_fb fb = { .fd = -1 };
    struct pv_video *vid = NULL;
    char png_dir[4096] = "";
    avb_arena_init(&a, "preview", mem, sizeof mem);
    char basis[AVB_PATH_MAX];
    int rc = avb_path_find(AVB_PATH_BASIS, o.pan.basis, NULL, basis, sizeof basis, NULL);
    if (!rc) rc = blend_basis_load(&a, basis, &b);
    if (!rc) rc = o.demo ? blend_sched_parse(&s, blend_sched_demo, "demo", &b) : blend_sched_load(&s, o.sched, &b);
    if (!rc) rc = blend_eval_init(&e, &a, &b, s.n_faces);
    if (!rc) rc = pv_ctx_init(&c, &a, b.n_vertices, b.triangles, b.n_triangles);
    if (!rc) pv_ctx_paint(&c, b.neutral_mm_q10, b.landmarks, b.n_landmarks);
    if (!rc && o.beside) rc = pv_ppm_read(o.beside, &a, &cam);
    int cam_w = o.beside ? cam.w * o.pan.panel.h / (cam.h ? cam.h : 1) : 0;   /* camera scaled to the panel height */
    int W = cam_w + s.n_faces * o.pan.panel.w, H = o.pan.panel.h;
    W += W & 1;   /* even sizes for the video encoder */
    H += H & 1;
    if (!rc) rc = pv_image_init(&im, &a, W, H);
    if (rc) return 1;
    pv_view_fit(&view, &c, b.neutral_mm_q10, o.pan.panel.w, o.pan.panel.h, o.yaw);
    if (o.pan.out && strcmp(o.pan.out, "-")) {
        vid = pv_video_open(o.pan.out, s.fps, W, H);
        if (!vid) return 1;
        if (o.png_dir) snprintf(png_dir, sizeof png_dir, "%s", o.png_dir);
        else {
            snprintf(png_dir, sizeof png_dir, "%s", o.pan.out);
            char *dot = strrchr(png_dir, '.');
            if (dot && !strchr(dot, '/')) *dot = 0;
            strncat(png_dir, "_png", sizeof png_dir - strlen(png_dir) - 1);
        }
    } else if (o.png_dir) {
        snprintf(png_dir, sizeof png_dir, "%s", o.png_dir);
    }
    if (png_dir[0] && mkdir(png_dir, 0755) && errno != EEXIST) {
        fprintf(stderr, "avatarbox preview: mkdir %s: %s\n", png_dir, strerror(errno));
        return 1;
    }
    if (o.pan.fb && pv_fb_open(&fb, o.pan.fb, o.pan.fb_geom)) return 1;
    int every = o.png_every > 0 ? o.png_every : s.fps, frames = blend_sched_frames(&s), pngs = 0;
    for (int fr = 0; fr < frames && !rc; fr++) {
        int32_t t_ms = (int32_t)((int64_t)fr * 1000 / s.fps);
        for (int f = 0; f < s.n_faces; f++) blend_sched_sample(&s, t_ms, f, b.n_targets, blend_eval_weights(&e, f));
        rc = blend_eval_faces(&e, s.n_faces);
        pv_image_fill(&im, 60, 64, 72);
        if (o.beside)   /* nearest-neighbour scale of the camera image to the panel height */
            for (int y = 0; y < H && y < o.pan.panel.h; y++)
                for (int x = 0; x < cam_w; x++) {
                    const uint8_t *sp = cam.rgb + (long)(y * cam.h / o.pan.panel.h) * cam.stride + (x * cam.w / cam_w) * 3;
                    memcpy(im.rgb + (long)y * im.stride + x * 3, sp, 3);
                }
        for (int f = 0; f < s.n_faces && !rc; f++) {
            rc = pv_render_q10(&c, &im, cam_w + f * o.pan.panel.w, 0, o.pan.panel.w, o.pan.panel.h, blend_eval_mesh(&e, f), &view);
        }
        if (!rc && vid) rc = pv_video_write(vid, &im);
        if (!rc && png_dir[0] && fr % every == 0) {
            char path[4200];
            snprintf(path, sizeof path, "%s/frame_%04d.png", png_dir, fr);
            rc = pv_png_write(path, &im);
            pngs++;
        }
        if (!rc && fb.mem) pv_fb_show(&fb, &im);
    }
    pv_video_close(vid);
    pv_fb_close(&fb);
    if (rc) {
        fprintf(stderr, "avatarbox preview: failed at a frame (%s)\n", strerror(-rc));
        return 1;
    }
    printf("avatarbox preview: %d frames of %dx%d at %d fps, %d face(s)%s%s, %d PNGs in %s%s%s\n", frames, W, H, s.fps,
           s.n_faces, vid ? " -> " : "", vid ? o.pan.out : "", pngs, png_dir[0] ? png_dir : "-", o.pan.fb ? ", fb " : "",
           o.pan.fb ? o.pan.fb : "");
    return 0;
}
