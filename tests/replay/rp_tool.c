/* SPDX-License-Identifier: Apache-2.0 */
/* rp_tool.c — helpers of tests/replay/test_fn_peer.sh (test code, not a product tool).
 *
 *   rp_tool frames DIR N
 *       writes N pattern frames: DIR/d/NNN.raw (640x480 uint16 host-endian, value
 *       (2x + y + 13i) % 2000) and DIR/b/NNN.raw (640x480 GRBG, (x + 2y + 5i) & 255), inputs of
 *       `avatarbox synth --depth DIR/d --bayer DIR/b`.
 *   rp_tool check OUTDIR DEPTHSPEC BAYERSPEC N [rgb|bayer|nodepth-bayer] [mm|11bit]
 *       checks a fn_peer directory against the frames the capture was made from (read through
 *       cap_frames, so any spec avatarbox synth takes): N d- files whose values equal input frame
 *       i (11bit) or lie in 1..10000 mm where the input is valid (mm); N b- files equal to the input
 *       Bayer frame, or N r- files whose colour at each GRBG site equals the input Bayer byte;
 *       timestamps advancing by 2,002,155 (depth) and 2,000,287/288 (video) ticks.
 * Prints "ok"/"not ok" lines per check; exit 0 when all pass. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "capture/cap_frames.h"

#define W 640
#define H 480
#define DEPTH_DT 2002155u    /* depth frame delta in device ticks (capture-format.md 4) */
#define VIDEO_DT_LO 2000287u /* video deltas alternate 287/288 */

static int failures;

static void report(int ok, const char *what, const char *detail)
{
    printf("%s - %s%s%s\n", ok ? "ok" : "not ok", what, detail && *detail ? ": " : "", detail ? detail : "");
    if (!ok) failures++;
}

static int write_all(const char *path, const void *p, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f) { fprintf(stderr, "rp_tool: cannot create %s: %s\n", path, strerror(errno)); return -1; }
    int r = fwrite(p, 1, n, f) == n ? 0 : -1;
    if (fclose(f) != 0) r = -1;
    return r;
}

static int cmd_frames(const char *dir, int n)
{
    static uint16_t d[W * H];
    static uint8_t b[W * H];
    char p[4096];
    mkdir(dir, 0755);
    snprintf(p, sizeof p, "%s/d", dir); mkdir(p, 0755);
    snprintf(p, sizeof p, "%s/b", dir); mkdir(p, 0755);
    for (int i = 0; i < n; i++) {
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                d[y * W + x] = (uint16_t)((2 * x + y + 13 * i) % 2000);
                b[y * W + x] = (uint8_t)(x + 2 * y + 5 * i);
            }
        snprintf(p, sizeof p, "%s/d/%03d.raw", dir, i);
        if (write_all(p, d, sizeof d)) return 1;
        snprintf(p, sizeof p, "%s/b/%03d.raw", dir, i);
        if (write_all(p, b, sizeof b)) return 1;
    }
    return 0;
}

static uint8_t *load(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long sz = ftell(f);
    fseek(f, 0, SEEK_SET);
    uint8_t *p = malloc((size_t)sz + 1);
    if (p && fread(p, 1, (size_t)sz, f) != (size_t)sz) { free(p); p = NULL; }
    fclose(f);
    *n = (size_t)sz;
    return p;
}

/* Frame data of a fn_peer file after its exact header, or NULL (reported). */
static const uint8_t *body(const uint8_t *p, size_t n, const char *hdr, size_t want, const char *name)
{
    size_t hl = strlen(hdr);
    char why[256];
    if (n != hl + want || memcmp(p, hdr, hl)) {
        snprintf(why, sizeof why, "%s: %zu bytes, want header '%.16s' + %zu", name, n, hdr, want);
        report(0, "file format", why);
        return NULL;
    }
    return p + hl;
}

int main(int argc, char **argv)
{
    if (argc == 4 && !strcmp(argv[1], "frames")) return cmd_frames(argv[2], atoi(argv[3]));
    if (argc < 6 || strcmp(argv[1], "check")) {
        fprintf(stderr, "usage: rp_tool frames DIR N | rp_tool check OUTDIR DEPTHSPEC BAYERSPEC N [rgb|bayer|nodepth-bayer] [mm|11bit]\n");
        return 2;
    }
    const char *out = argv[2];
    int n = atoi(argv[5]);
    const char *vmode = argc > 6 ? argv[6] : "bayer", *dmode = argc > 7 ? argv[7] : "11bit";
    int want_depth = strcmp(vmode, "nodepth-bayer") != 0, rgb = !strcmp(vmode, "rgb"), mm = !strcmp(dmode, "mm");
    struct cap_frame_seq *ds = NULL, *bs = NULL;
    if (cap_frame_seq_open(argv[3], CAP_FRAMES_DEPTH, &ds) || cap_frame_seq_open(argv[4], CAP_FRAMES_BAYER, &bs)) return 1;
    char path[4096], line[512], why[512];
    snprintf(path, sizeof path, "%s/INDEX.txt", out);
    FILE *idx = fopen(path, "r");
    if (!idx) { report(0, "INDEX.txt", path); return 1; }
    static uint8_t packed[CAP_DEPTH_FRAME_BYTES], bayer[CAP_BAYER_FRAME_BYTES];
    static uint16_t ref[W * H];
    int nd = 0, nv = 0, bad_d = 0, bad_v = 0, bad_ts_d = 0, bad_ts_v = 0, mm_valid = 0;
    uint32_t last_d = 0, last_v = 0;
    while (fgets(line, sizeof line, idx)) {
        line[strcspn(line, "\r\n")] = 0;
        char type = line[0];
        const char *dash = strrchr(line, '-');
        uint32_t ts = dash ? (uint32_t)strtoul(dash + 1, NULL, 10) : 0;
        snprintf(path, sizeof path, "%s/%s", out, line);
        size_t sz;
        uint8_t *p = load(path, &sz);
        if (!p) { report(0, "listed file readable", path); continue; }
        if (type == 'd') {
            const uint8_t *px = body(p, sz, "P5 640 480 65535\n", W * H * 2, line);
            if (px && nd < n && cap_frame_seq_load(ds, (uint32_t)nd, packed) == 0) {
                cap_depth_unpack11(packed, ref);
                for (int k = 0; k < W * H; k++) {
                    uint16_t v;
                    memcpy(&v, px + 2 * k, 2);
                    if (!mm && v != ref[k]) bad_d++;
                    if (mm && ref[k] < 2047 && (v > 10000)) bad_d++;
                    if (mm && v > 0 && v <= 10000) mm_valid++;
                }
            }
            if (nd > 0 && ts - last_d != DEPTH_DT) bad_ts_d++;
            last_d = ts;
            nd++;
        } else if (type == 'b' || type == 'r') {
            const uint8_t *px = rgb ? body(p, sz, "P6 640 480 255\n", W * H * 3, line)
                                    : body(p, sz, "P5 640 480 255\n", W * H, line);
            if ((type == 'r') != rgb) report(0, "video file type", line);
            if (px && nv < n && cap_frame_seq_load(bs, (uint32_t)nv, bayer) == 0) {
                for (int y = 0; y < H; y++)
                    for (int x = 0; x < W; x++) {
                        int k = y * W + x;
                        /* GRBG: even rows G R, odd rows B G; libfreenect keeps each site's own colour */
                        int ch = (y % 2 == 0) ? (x % 2 == 0 ? 1 : 0) : (x % 2 == 0 ? 2 : 1);
                        uint8_t v = rgb ? px[3 * k + ch] : px[k];
                        if (v != bayer[k]) bad_v++;
                    }
            }
            if (nv > 0 && ts - last_v != VIDEO_DT_LO && ts - last_v != VIDEO_DT_LO + 1) bad_ts_v++;
            last_v = ts;
            nv++;
        }
        free(p);
    }
    fclose(idx);
    if (want_depth) {
        snprintf(why, sizeof why, "%d depth frames, want %d", nd, n); report(nd == n, "depth frame count", why);
        snprintf(why, sizeof why, "%d wrong pixels", bad_d); report(bad_d == 0, mm ? "depth mm range" : "depth values", why);
        if (mm) { snprintf(why, sizeof why, "%d valid mm pixels", mm_valid); report(mm_valid > W * H / 4, "depth mm present", why); }
        snprintf(why, sizeof why, "%d wrong deltas", bad_ts_d); report(bad_ts_d == 0, "depth timestamps", why);
    }
    snprintf(why, sizeof why, "%d video frames, want %d", nv, n); report(nv == n, "video frame count", why);
    snprintf(why, sizeof why, "%d wrong sites", bad_v); report(bad_v == 0, rgb ? "rgb at bayer sites" : "bayer values", why);
    snprintf(why, sizeof why, "%d wrong deltas", bad_ts_v); report(bad_ts_v == 0, "video timestamps", why);
    cap_frame_seq_close(ds);
    cap_frame_seq_close(bs);
    return failures ? 1 : 0;
}
