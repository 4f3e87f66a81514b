/* SPDX-License-Identifier: Apache-2.0 */
/* cmd_faces.c — `avatarbox faces IMAGE... [--depth MM.pgm]`: one JSON line per face found.
 *
 * For each image, through the stage runner in photograph mode (runner.h, faces_still): the
 * detector (--detector hog, the default: dlib's HOG detector, fixed path, its box is the landmark
 * box, --upsample 1 finds faces down to ~40 px; --detector haar: our fixed-point cascade, full
 * search, the box converted to the dlib convention), the 68 landmarks from both paths (fixed point, the product; float, dlib's own
 * arithmetic, when build/models/lm68_ref.bin exists), and the head pose (PnP against the canonical
 * face; with --depth, a 16-bit host-endian PGM of millimetres registered to the image, the 3D
 * lift, per-point occlusion and the weighted Kabsch fit). Fields:
 *   {"image":..., "face":i, "box":[x,y,w,h] (detector), "box_dlib":[l,t,r,b] (inclusive),
 *    "neighbors":n, "points":[[x,y]...] (fixed path, px, 2 decimals), "points_float":[[x,y]...]
 *    (dlib's integer points, or null), "pose":{"method":"kabsch"|"pnp","yaw_deg","pitch_deg",
 *    "roll_deg","t_mm":[x,y,z],"rms","points_used"}, "occluded":[i...] (with --depth only)}
 * and for an image with no face one record {"image":...,"faces":0} (plus a line on stderr), so
 * every image read gets at least one line (usage() documents every field for users).
 * A tool: memory is ordinary heap (the runner's arena grows with the largest image). Exit 0 when
 * every image was read (with or without faces), 1 when an image cannot be read, 2 usage. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "app/commands.h"
#include "app/settings.h"
#include "core/arena.h"
#include "core/log.h"
#include "core/paths.h"
#include "detect/detect.h"
#include "input/input.h"
#include "landmarks/landmarks.h"
#include "pose/pose.h"
#include "preprocess/preprocess.h"
#include "runner/runner.h"


static void usage(FILE *f)
{
    fprintf(f, "usage: avatarbox faces IMAGE... [--depth MM.pgm] [--models DIR] [--detector hog|haar] [--upsample 0|1]\n"
               "                 [--min-size PX]   (--min-size: Haar only)\n"
               "  --depth MM.pgm   16-bit PGM of millimetres registered to the (single) image: 3D pose, occlusion\n"
               "  --models DIR     the converted models (default build/models)\n"
               "  --detector D     hog (default: dlib's HOG detector, our fixed-point port) or haar (our cascade)\n"
               "  --upsample 1     HOG on the image doubled: faces down to about 40 px (default 0: about 80 px)\n"
               "  --min-size PX    the Haar search's smallest face\n"
               "Prints one JSON line per face found, in image order:\n"
               "  image         the IMAGE argument as given (a JSON string: quotes and backslashes escaped)\n"
               "  face          index of the face in this image, from 0\n"
               "  box           [x,y,w,h]: the detector's box in px\n"
               "  box_dlib      [left,top,right,bottom]: the landmark box in dlib's convention (inclusive)\n"
               "  neighbors     detections merged into this face (Haar), 0 for HOG\n"
               "  points        68 [x,y] landmarks in px, 2 decimals: the fixed-point path (the product)\n"
               "  points_float  68 [x,y] integer landmarks of dlib's own float arithmetic (from\n"
               "                DIR/lm68_ref.bin), or null when that model is absent\n"
               "  pose          {method: \"pnp\" (image only) or \"kabsch\" (with --depth), yaw_deg, pitch_deg,\n"
               "                roll_deg, t_mm: [x,y,z] head position in camera mm, rms: fit residual (px for\n"
               "                pnp, mm for kabsch), points_used: landmarks in the fit}, or null when no\n"
               "                pose could be fitted\n"
               "  occluded      (with --depth only) indices of the landmarks hidden behind something nearer\n"
               "An image with no face gets one line {\"image\":IMAGE,\"faces\":0} and a message on stderr\n"
               "(\"IMAGE: no face found\"), so every image read has a line; select faces with jq 'select(.points)'.\n"
               "Exit status: 0 every image was read (with or without faces), 1 an image could not be read\n"
               "or is over the detector's limit (the others are still processed), 2 usage error.\n");
}

static void *arena_block(struct avb_arena *a, const char *name, size_t bytes)
{
    void *m = malloc(bytes);
    if (m) avb_arena_init(a, name, m, bytes);
    return m;
}

/* The stage runner for photographs up to w x h: reopened (models loaded again) only when an image
 * is larger than every one before it. */
struct still_runner {
    struct rn_config c;
    void *mem;
    struct avb_arena a;
    struct rn *rn;
};

static int still_fit(struct still_runner *sr, int w, int h)
{
    if (sr->rn && w <= sr->c.w && h <= sr->c.h) return 0;
    free(sr->mem);
    sr->mem = NULL;
    sr->rn = NULL;
    if (w > sr->c.w) sr->c.w = w;
    if (h > sr->c.h) sr->c.h = h;
    size_t need;
    int r = rn_arena_bytes(&sr->c, &need);
    if (r) return r;
    if (!(sr->mem = arena_block(&sr->a, "faces", need))) return -ENOMEM;
    return rn_open(&sr->c, &sr->a, &sr->rn);
}

static int load_depth(const char *path, int w, int h, uint16_t **out)
{
    FILE *f = fopen(path, "rb");
    if (!f) { LOG_E("faces", "%s: %s", path, strerror(errno)); return -errno; }
    int pw, ph, max;
    if (fscanf(f, "P5 %d %d %d", &pw, &ph, &max) != 3 || fgetc(f) == EOF || max != 65535) {
        LOG_E("faces", "%s: not a 16-bit PGM (P5 W H 65535)", path);
        fclose(f);
        return -EINVAL;
    }
    if (pw != w || ph != h) {
        LOG_E("faces", "%s: depth is %dx%d but the image is %dx%d", path, pw, ph, w, h);
        fclose(f);
        return -EINVAL;
    }
    uint16_t *d = malloc((size_t)w * h * 2);
    size_t got = d ? fread(d, 2, (size_t)w * h, f) : 0;
    fclose(f);
    if (got != (size_t)w * h) { LOG_E("faces", "%s: truncated", path); free(d); return -EINVAL; }
    *out = d;
    return 0;
}

/* A JSON string: the image name as given, with '"', '\\' and control characters escaped. */
static void print_json_string(const char *v)
{
    putchar('"');
    for (const unsigned char *p = (const unsigned char *)v; *p; p++) {
        if (*p == '"' || *p == '\\') printf("\\%c", *p);
        else if (*p < 0x20) printf("\\u%04x", *p);
        else putchar(*p);
    }
    putchar('"');
}

/* The fixed path's points (pixel Q8, 2 decimals) or the float path's integer points. */
static void print_points(const struct lm_px_q8 *q8, const struct lm_shape *fl)
{
    printf("[");
    for (int i = 0; i < LM_POINTS; i++) {
        if (q8) printf("%s[%.2f,%.2f]", i ? "," : "", q8[i].x / 256.0, q8[i].y / 256.0);
        else printf("%s[%d,%d]", i ? "," : "", (int)fl->px[i].x, (int)fl->px[i].y);
    }
    printf("]");
}

int cmd_faces(int argc, char **argv)
{
    static const struct option opts[] = {
        { "depth", required_argument, NULL, 'd' }, { "models", required_argument, NULL, 'm' },
        { "min-size", required_argument, NULL, 's' }, { "help", no_argument, NULL, 'h' },
        { "detector", required_argument, NULL, 'D' }, { "upsample", required_argument, NULL, 'u' }, { 0 } };
    const char *depth_path = NULL, *models = ""; /* "" = the search of core/paths.h */
    int min_size = 0, opt, detector = FACES_DET_HOG, upsample = 0;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "d:m:s:h", opts, NULL)) != -1) {
        switch (opt) {
        case 'd': depth_path = optarg; break;
        case 'm': models = optarg; break;
        case 's': min_size = atoi(optarg); break;
        case 'D':
            if (!strcmp(optarg, "hog") || !strcmp(optarg, "haar")) {
                detector = !strcmp(optarg, "hog") ? FACES_DET_HOG : FACES_DET_HAAR;
                break;
            }
            fprintf(stderr, "avatarbox faces: --detector %s: one of hog|haar\n", optarg);
            return 2;
        case 'u':
            if (!strcmp(optarg, "0") || !strcmp(optarg, "1")) { upsample = optarg[0] - '0'; break; }
            fprintf(stderr, "avatarbox faces: --upsample %s: 0 or 1\n", optarg);
            return 2;
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 2;
        }
    }
    if (optind >= argc) { usage(stderr); return 2; }
    if (depth_path && argc - optind != 1) { fprintf(stderr, "avatarbox faces: --depth goes with one image\n"); return 2; }

    /* the stage runner in photograph mode (faces_still: a whole sweep, every detection fitted),
     * and dlib's float path beside it when the reference blob was built */
    static struct faces_settings fs;
    struct avb_settings defaults;
    if (avb_settings_defaults(&defaults)) return 1;
    fs = defaults.faces;
    fs.enabled = true;
    fs.detector = detector;
    fs.hog_upsample = upsample;
    if (snprintf(fs.models, sizeof fs.models, "%s", models) >= (int)sizeof fs.models) {
        fprintf(stderr, "avatarbox faces: --models %s: path too long\n", models);
        return 2;
    }
    struct still_runner sr = { .c = { .faces = &fs, .still = 1 } };
    char ref_path[AVB_PATH_MAX];
    struct avb_arena ra;
    size_t need_ref = 0;
    struct lm_model *lm_ref = NULL;
    void *ref_mem = NULL;
    if (avb_path_search(AVB_PATH_MODELS, fs.models, FACES_LM_REF_MODEL, ref_path, sizeof ref_path, NULL, NULL, 0) == 0 &&
        access(ref_path, R_OK) == 0 &&
        lm_model_arena_bytes(ref_path, &need_ref) == 0 && (ref_mem = arena_block(&ra, "faces ref", need_ref + 4096)) &&
        lm_model_load(ref_path, &ra, &lm_ref))
        lm_ref = NULL;

    int status = 0;
    for (int a = optind; a < argc; a++) {
        uint8_t *rgb = NULL, *avg = NULL;
        int w, h;
        if (inp_load_image(argv[a], &rgb, &w, &h)) { status = 1; continue; }
        uint16_t *depth = NULL;
        const struct rn_result *res = NULL;
        if (w > AVB_DET_MAX_SIDE || h > AVB_DET_MAX_SIDE) {
            LOG_E("faces", "%s: %dx%d pixels, larger than the detector's limit of %d px per side (scale it down)",
                  argv[a], w, h, AVB_DET_MAX_SIDE);
            status = 1;
            goto next;
        }
        if (depth_path && load_depth(depth_path, w, h, &depth)) { status = 1; goto next; }
        if (still_fit(&sr, w, h)) {
            LOG_E("faces", "%s: %dx%d: the face stages cannot be set up for this image", argv[a], w, h);
            status = 1;
            goto next;
        }
        if (min_size > 0) faces_set_min_size(rn_faces(sr.rn), min_size);
        struct avb_rgb view = { rgb, w, h, w * 3 };
        struct avb_depth dv = { depth, w, h, w };
        if (rn_image_frame(sr.rn, &view, depth ? &dv : NULL, 0, RN_SCENE_CUT | RN_FULL_SEARCH, &res)) {
            status = 1;
            goto next;
        }
        if (lm_ref && !(avg = malloc((size_t)w * h))) { status = 1; goto next; }
        if (avg) pre_rgb_to_avg(rgb, avg, (size_t)w * h);
        if (res->faces.n == 0) {
            printf("{\"image\":");
            print_json_string(argv[a]);
            printf(",\"faces\":0}\n");
            LOG_W("faces", "%s: no face found (%dx%d, detector %s%s)", argv[a], w, h, detector == FACES_DET_HOG ? "hog" : "haar",
                  detector == FACES_DET_HOG && !upsample ? "; --upsample 1 finds faces down to about 40 px" : "");
        }
        for (int i = 0; i < res->faces.n; i++) {
            const struct faces_face *fc = &res->faces.face[i];
            const struct pose_result *pr = &fc->pose;
            struct lm_shape fl;
            int have_float = lm_ref && lm_fit_float(lm_ref, &(struct avb_grey){ avg, w, h, w }, &fc->box, &fl) == 0;
            printf("{\"image\":");
            print_json_string(argv[a]);
            printf(",\"face\":%d,\"box\":[%d,%d,%d,%d],\"box_dlib\":[%d,%d,%d,%d],\"neighbors\":%d,"
                   "\"points\":", i, (int)fc->det.x, (int)fc->det.y, (int)fc->det.w, (int)fc->det.h,
                   (int)fc->box.left, (int)fc->box.top, (int)fc->box.right, (int)fc->box.bottom, (int)fc->det.neighbors);
            print_points(fc->pts, NULL);
            printf(",\"points_float\":");
            if (have_float) print_points(NULL, &fl);
            else printf("null");
            if (fc->pose_ok) {
                printf(",\"pose\":{\"method\":\"%s\",\"yaw_deg\":%.2f,\"pitch_deg\":%.2f,\"roll_deg\":%.2f,"
                       "\"t_mm\":[%.1f,%.1f,%.1f],\"rms\":%.2f,\"points_used\":%d}",
                       pr->method == POSE_KABSCH ? "kabsch" : "pnp", q16_to_double(pr->yaw_q16) * 180 / M_PI,
                       q16_to_double(pr->pitch_q16) * 180 / M_PI, q16_to_double(pr->roll_q16) * 180 / M_PI,
                       pr->t_mm_q4[0] / 16.0, pr->t_mm_q4[1] / 16.0, pr->t_mm_q4[2] / 16.0, pr->rms_q8 / 256.0,
                       pr->n_used);
            } else {
                printf(",\"pose\":null");
            }
            if (depth) {
                printf(",\"occluded\":[");
                for (int k = 0, first = 1; k < LM_POINTS; k++)
                    if (fc->pose_ok && (pr->flags[k] & POSE_PT_OCCLUDED)) { printf("%s%d", first ? "" : ",", k); first = 0; }
                printf("]");
            }
            printf("}\n");
        }
        fflush(stdout);
    next:
        free(rgb); free(avg); free(depth);
    }
    free(sr.mem);
    free(ref_mem);
    return status;
}
