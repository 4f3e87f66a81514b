/* cmd_faces.c — `avatarbox faces IMAGE... [--depth MM.pgm]`: one JSON line per face found.
 *
 * For each image: the detector (--detector hog, the default: dlib's HOG detector, fixed path, its
 * box is the landmark box, --upsample 1 finds faces down to ~40 px; --detector haar: our
 * fixed-point cascade, full search, the box converted to the dlib convention), the 68 landmarks from both paths (fixed point, the product; float, dlib's own
 * arithmetic, when build/models/lm68_ref.bin exists), and the head pose (PnP against the canonical
 * face; with --depth, a 16-bit host-endian PGM of millimetres registered to the image, the 3D
 * lift, per-point occlusion and the weighted Kabsch fit). Fields:
 *   {"image":..., "face":i, "box":[x,y,w,h] (detector), "box_dlib":[l,t,r,b] (inclusive),
 *    "neighbors":n, "points":[[x,y]...] (fixed path, px, 2 decimals), "points_float":[[x,y]...]
 *    (dlib's integer points, or null), "pose":{"method":"kabsch"|"pnp","yaw_deg","pitch_deg",
 *    "roll_deg","t_mm":[x,y,z],"rms"}, "occluded":[i...] (with --depth only)}
 * A tool: memory is ordinary heap, sized per image. Exit 0, 1 when an image cannot be read. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "app/commands.h"
#include "core/arena.h"
#include "core/log.h"
#include "detect/detect.h"
#include "detect/hog.h"
#include "input/input.h"
#include "landmarks/landmarks.h"
#include "pose/pose.h"
#include "preprocess/preprocess.h"

#define MAX_FACES 64

static void usage(FILE *f)
{
    fprintf(f, "usage: avatarbox faces IMAGE... [--depth MM.pgm] [--models DIR] [--detector hog|haar] [--upsample 0|1]\n"
               "                 [--min-size PX]   (--min-size: Haar only)\n"
               "  prints one JSON line per face: box, 68 points (fixed and float paths), pose, occlusion\n");
}

static void *arena_block(struct avb_arena *a, const char *name, size_t bytes)
{
    void *m = malloc(bytes);
    if (m) avb_arena_init(a, name, m, bytes);
    return m;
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

/* HOG detection on one grey image into boxes (x, y, w, h = the dlib box). Memory: heap, per image. */
static int hog_boxes(const struct avb_hog_model *hm, const uint8_t *luma, int w, int h, int upsample,
                     struct avb_det_box *boxes, int max)
{
    struct avb_arena ha;
    void *mem = arena_block(&ha, "faces hog", avb_hog_arena_bytes(hm, w, h, upsample) + 4096);
    struct avb_hog *hog;
    struct avb_hog_box hb[MAX_FACES];
    int n = -ENOMEM;
    if (mem && (n = avb_hog_init(&hog, hm, &ha, w, h, upsample)) == 0) {
        struct avb_hog_params hp;
        avb_hog_params_default(&hp);
        hp.upsample = upsample;
        const struct avb_grey g = { luma, w, h, w };
        n = avb_hog_detect(hog, &g, &hp, hb, max < MAX_FACES ? max : MAX_FACES, NULL);
        for (int i = 0; i < n; i++)
            boxes[i] = (struct avb_det_box){ hb[i].left, hb[i].top, hb[i].right - hb[i].left + 1,
                                             hb[i].bottom - hb[i].top + 1, 0, 0 };
    }
    free(mem);
    return n;
}

static void print_points(const struct lm_shape *s, int fixed)
{
    printf("[");
    for (int i = 0; i < LM_POINTS; i++) {
        if (fixed) printf("%s[%.2f,%.2f]", i ? "," : "", s->q8[i].x / 256.0, s->q8[i].y / 256.0);
        else printf("%s[%d,%d]", i ? "," : "", (int)s->px[i].x, (int)s->px[i].y);
    }
    printf("]");
}

int cmd_faces(int argc, char **argv)
{
    static const struct option opts[] = {
        { "depth", required_argument, NULL, 'd' }, { "models", required_argument, NULL, 'm' },
        { "min-size", required_argument, NULL, 's' }, { "help", no_argument, NULL, 'h' },
        { "detector", required_argument, NULL, 'D' }, { "upsample", required_argument, NULL, 'u' }, { 0 } };
    const char *depth_path = NULL, *models = "build/models";
    int min_size = 0, opt, use_hog = 1, upsample = 0;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "d:m:s:h", opts, NULL)) != -1) {
        switch (opt) {
        case 'd': depth_path = optarg; break;
        case 'm': models = optarg; break;
        case 's': min_size = atoi(optarg); break;
        case 'D':
            if (!strcmp(optarg, "hog") || !strcmp(optarg, "haar")) { use_hog = !strcmp(optarg, "hog"); break; }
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

    /* models: detector, compact landmark blob, and the reference blob when it was built */
    char path[1024], ref_path[1024];
    struct avb_arena ma, ra;
    size_t need = 0, need_ref = 0;
    snprintf(path, sizeof path, "%s/lm68.bin", models);
    snprintf(ref_path, sizeof ref_path, "%s/lm68_ref.bin", models);
    if (lm_model_arena_bytes(path, &need)) return 1;
    int have_ref = lm_model_arena_bytes(ref_path, &need_ref) == 0;
    if (!arena_block(&ma, "faces models", need + (8u << 20))) return 1;
    struct lm_model *lm, *lm_ref = NULL;
    struct avb_det_model *dm;
    snprintf(path, sizeof path, "%s/lm68.bin", models);
    if (lm_model_load(path, &ma, &lm)) return 1;
    snprintf(path, sizeof path, "%s/face_cascade.bin", models);
    if (avb_det_model_load_file(&dm, path, &ma)) return 1;
    struct avb_hog_model *hm = NULL;
    snprintf(path, sizeof path, "%s/face_hog.bin", models);
    if (use_hog && avb_hog_model_load_file(&hm, path, &ma)) return 1;
    if (have_ref && arena_block(&ra, "faces ref", need_ref + 4096) && lm_model_load(ref_path, &ra, &lm_ref))
        lm_ref = NULL;
    struct avb_det_params dp;
    avb_det_params_default(&dp, dm);
    if (min_size > 0) dp.min_size = min_size;
    struct pose_params pp;
    pose_params_default(&pp);
    struct pose_camera cam;
    pose_camera_kinect(&cam);

    int status = 0;
    for (int a = optind; a < argc; a++) {
        uint8_t *rgb = NULL;
        int w, h;
        if (inp_load_image(argv[a], &rgb, &w, &h)) { status = 1; continue; }
        size_t n = (size_t)w * h;
        uint8_t *luma = malloc(n), *avg = malloc(n);
        uint16_t *depth = NULL;
        struct avb_arena da;
        void *dmem = arena_block(&da, "faces detector", (size_t)(w + 1) * (h + 1) * 8 + (4u << 20));
        struct avb_det *det;
        if (!luma || !avg || !dmem || avb_det_init(&det, dm, &da, w, h) ||
            (depth_path && load_depth(depth_path, w, h, &depth))) {
            status = 1;
            goto next;
        }
        pre_rgb_to_luma(rgb, luma, n);
        pre_rgb_to_avg(rgb, avg, n);
        struct avb_det_box boxes[MAX_FACES];
        struct avb_det_stats ds;
        int nb = use_hog ? hog_boxes(hm, luma, w, h, upsample, boxes, MAX_FACES)
                         : avb_det_detect(det, luma, w, h, w, NULL, &dp, boxes, MAX_FACES, &ds);
        if (nb < 0) { status = 1; goto next; }
        for (int i = 0; i < nb; i++) {
            struct avb_det_box db = boxes[i]; /* HOG: already the dlib box */
            if (!use_hog) avb_det_box_to_dlib(dm, &boxes[i], &db);
            struct lm_box box = { db.x, db.y, db.x + db.w - 1, db.y + db.h - 1 };
            struct lm_shape fx, fl;
            if (lm_fit_fixed(lm, avg, w, h, w, &box, &fx)) { status = 1; continue; }
            int have_float = lm_ref && lm_fit_float(lm_ref, avg, w, h, w, &box, &fl) == 0;
            struct pose_depth pd = { depth, w, h, w };
            struct pose_result pr;
            int pose_ok = pose_estimate(&pose_canon68, &pp, &cam, fx.q8, depth ? &pd : NULL, &pr) == 0;
            printf("{\"image\":\"%s\",\"face\":%d,\"box\":[%d,%d,%d,%d],\"box_dlib\":[%d,%d,%d,%d],\"neighbors\":%d,"
                   "\"points\":", argv[a], i, (int)boxes[i].x, (int)boxes[i].y, (int)boxes[i].w, (int)boxes[i].h,
                   (int)box.left, (int)box.top, (int)box.right, (int)box.bottom, (int)boxes[i].neighbors);
            print_points(&fx, 1);
            printf(",\"points_float\":");
            if (have_float) print_points(&fl, 0);
            else printf("null");
            if (pose_ok) {
                printf(",\"pose\":{\"method\":\"%s\",\"yaw_deg\":%.2f,\"pitch_deg\":%.2f,\"roll_deg\":%.2f,"
                       "\"t_mm\":[%.1f,%.1f,%.1f],\"rms\":%.2f,\"points_used\":%d}",
                       pr.method == POSE_KABSCH ? "kabsch" : "pnp", q16_to_double(pr.yaw_q16) * 180 / M_PI,
                       q16_to_double(pr.pitch_q16) * 180 / M_PI, q16_to_double(pr.roll_q16) * 180 / M_PI,
                       pr.t_mm_q4[0] / 16.0, pr.t_mm_q4[1] / 16.0, pr.t_mm_q4[2] / 16.0, pr.rms_q8 / 256.0,
                       pr.n_used);
            } else {
                printf(",\"pose\":null");
            }
            if (depth) {
                printf(",\"occluded\":[");
                for (int k = 0, first = 1; k < LM_POINTS; k++)
                    if (pose_ok && (pr.flags[k] & POSE_PT_OCCLUDED)) { printf("%s%d", first ? "" : ",", k); first = 0; }
                printf("]");
            }
            printf("}\n");
        }
        fflush(stdout);
    next:
        free(rgb); free(luma); free(avg); free(depth); free(dmem);
    }
    return status;
}
