/* SPDX-License-Identifier: Apache-2.0 */
/* dump_seq.h — a capture dumped by `avatarbox dump --depth registered` (INDEX.txt, r-*.ppm RGB,
 * d-*.pgm registered mm, host-endian) read back in timestamp order, each video frame paired with
 * the latest depth frame before it as the loop pairs them; and the scene truth (avb-mkscene's
 * scene.txt: frame, detector box x y w h, head mm; one line per person). Test and benchmark code:
 * malloc and stdio are fine here. */
#ifndef AVB_DUMP_SEQ_H
#define AVB_DUMP_SEQ_H
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DS_W 640
#define DS_H 480
#define DS_MAX 800
#define DS_TRUTH_MAX 4

struct ds_seq {
    char dir[1024];
    int n;                      /* entries (video and depth) in timestamp order */
    char names[DS_MAX][64];
    int order[DS_MAX];
};
struct ds_truth { int n_frames, per_frame; int box[1000][DS_TRUTH_MAX][4]; int z[1000][DS_TRUTH_MAX]; };

static struct ds_seq *ds_sort_ctx;
static int ds_cmp(const void *a, const void *b)
{
    return strcmp(ds_sort_ctx->names[*(const int *)a] + 2, ds_sort_ctx->names[*(const int *)b] + 2);
}

static inline int ds_open(struct ds_seq *s, const char *dir)
{
    char idx[1100];
    snprintf(s->dir, sizeof s->dir, "%s", dir);
    snprintf(idx, sizeof idx, "%s/INDEX.txt", dir);
    FILE *fp = fopen(idx, "r");
    if (!fp) return -ENOENT;
    s->n = 0;
    while (s->n < DS_MAX && fscanf(fp, "%63s", s->names[s->n]) == 1)
        if ((s->names[s->n][0] == 'r' || s->names[s->n][0] == 'd') && s->names[s->n][1] == '-') { s->order[s->n] = s->n; s->n++; }
    fclose(fp);
    ds_sort_ctx = s;
    qsort(s->order, (size_t)s->n, sizeof s->order[0], ds_cmp);
    return s->n > 0 ? 0 : -ENODATA;
}

static inline int ds_read_pnm(const char *path, int want_max, void *dst, size_t bytes)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return -ENOENT;
    char magic[3] = { 0 };
    int w, h, mx;
    int ok = fscanf(fp, "%2s %d %d %d", magic, &w, &h, &mx) == 4 && fgetc(fp) != EOF && w == DS_W && h == DS_H &&
             (want_max ? mx == want_max : 1) && fread(dst, 1, bytes, fp) == bytes;
    fclose(fp);
    return ok ? 0 : -EINVAL;
}

/* Entry i (timestamp order): 1 = a video frame was read into rgb (depth holds the latest depth,
 * *have_depth says whether there was one), 0 = a depth frame was read (nothing to run), <0 error. */
static inline int ds_entry(const struct ds_seq *s, int i, uint8_t *rgb, uint16_t *depth, int *have_depth)
{
    char path[1200];
    const char *nm = s->names[s->order[i]];
    snprintf(path, sizeof path, "%s/%s", s->dir, nm);
    if (nm[0] == 'd') {
        *have_depth = ds_read_pnm(path, 65535, depth, (size_t)DS_W * DS_H * 2) == 0;
        return 0;
    }
    return ds_read_pnm(path, 255, rgb, (size_t)DS_W * DS_H * 3) == 0 ? 1 : -EINVAL;
}

/* scene.txt: "# comment" then "frame x y w h z" lines. */
static inline int ds_truth_load(struct ds_truth *t, const char *path)
{
    FILE *fp = fopen(path, "r");
    if (!fp) return -ENOENT;
    char line[256];
    memset(t, 0, sizeof *t);
    while (fgets(line, sizeof line, fp)) {
        int f, x, y, w, h;
        double z;
        if (line[0] == '#' || sscanf(line, "%d %d %d %d %d %lf", &f, &x, &y, &w, &h, &z) != 6) continue;
        if (f < 0 || f >= 1000) continue;
        if (f == 0) t->per_frame++;
        int k = 0;
        while (k < DS_TRUTH_MAX && t->box[f][k][2]) k++;
        if (k == DS_TRUTH_MAX) continue;
        t->box[f][k][0] = x; t->box[f][k][1] = y; t->box[f][k][2] = w; t->box[f][k][3] = h;
        t->z[f][k] = (int)z;
        if (f + 1 > t->n_frames) t->n_frames = f + 1;
    }
    fclose(fp);
    return t->n_frames > 0 ? 0 : -ENODATA;
}
#endif
