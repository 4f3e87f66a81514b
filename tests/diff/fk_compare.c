/* SPDX-License-Identifier: Apache-2.0 */
/* fk_compare.c — compares two fakenect-style directories frame by frame: ours (`avatarbox dump
 * --raw`, with damage.txt) and libfreenect's (tests/replay/fn_peer). Frames are matched by their
 * device timestamp (the TS in d-WALL-TS.pgm / b-WALL-TS.pgm).
 *
 *   fk_compare OURS THEIRS   prints "key value" lines, one per figure:
 *     depth_ours, depth_theirs, depth_matched, depth_identical, bayer_* likewise;
 *     damaged_ours              frames ours marked damaged (damage.txt)
 *     clean_differ              frames ours delivered undamaged that differ from libfreenect's (must be 0)
 *     damaged_rows_clean_elsewhere  damaged frames whose undamaged rows all equal libfreenect's
 *     damaged_rows_marked       damaged frames where every value of ours that differs from libfreenect's
 *                               (all in damaged rows) reads "no reading" (depth 2047, Bayer 0)
 *     theirs_stale              damaged depth frames where libfreenect's values in our damaged span
 *                               are its previous frame's (stale data from an earlier frame)
 * Exit 0 when it could read both, 1 on an unreadable input. Test tool: plain stdio, no limits on
 * allocation. */
#include <dirent.h>
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define W 640
#define H 480
#define MAXF 4096

struct frame { uint32_t ts; char path[600]; };
struct set { struct frame d[MAXF], b[MAXF]; int nd, nb; };
struct damage { uint32_t ts; int stream; unsigned char rows[H]; int damaged; };

static struct set ours, theirs;
static struct damage dmg[2 * MAXF];
static int ndmg;

static int cmp_ts(const void *a, const void *b)
{
    uint32_t x = ((const struct frame *)a)->ts, y = ((const struct frame *)b)->ts;
    return x < y ? -1 : x > y;
}

static int scan(const char *dir, struct set *s)
{
    DIR *d = opendir(dir);
    if (!d) { fprintf(stderr, "fk_compare: %s: %s\n", dir, strerror(errno)); return -1; }
    struct dirent *e;
    while ((e = readdir(d))) {
        char type;
        double wall;
        unsigned ts;
        char ext[8];
        if (sscanf(e->d_name, "%c-%lf-%u.%7s", &type, &wall, &ts, ext) != 4) continue;
        struct frame *f = NULL;
        if (type == 'd' && s->nd < MAXF) f = &s->d[s->nd++];
        else if (type == 'b' && s->nb < MAXF) f = &s->b[s->nb++];
        if (!f) continue;
        f->ts = ts;
        snprintf(f->path, sizeof f->path, "%s/%s", dir, e->d_name);
    }
    closedir(d);
    qsort(s->d, (size_t)s->nd, sizeof s->d[0], cmp_ts);
    qsort(s->b, (size_t)s->nb, sizeof s->b[0], cmp_ts);
    return 0;
}

static int load(const char *path, void *buf, size_t n, const char *hdr)
{
    FILE *f = fopen(path, "rb");
    if (!f) { fprintf(stderr, "fk_compare: %s: %s\n", path, strerror(errno)); return -1; }
    char h[32] = { 0 };
    size_t hl = strlen(hdr);
    int ok = fread(h, 1, hl, f) == hl && !memcmp(h, hdr, hl) && fread(buf, 1, n, f) == n;
    fclose(f);
    if (!ok) fprintf(stderr, "fk_compare: %s: not a %s file of the right size\n", path, hdr);
    return ok ? 0 : -1;
}

static void read_damage(const char *dir)
{
    char path[600], line[8192];
    snprintf(path, sizeof path, "%s/damage.txt", dir);
    FILE *f = fopen(path, "r");
    if (!f) return;
    while (fgets(line, sizeof line, f) && ndmg < 2 * MAXF) {
        if (line[0] == '#') continue;
        char stream[16], ranges[8000] = "";
        unsigned ts, pk, rows;
        int n = sscanf(line, "%15s %u %u %u %7999s", stream, &ts, &pk, &rows, ranges);
        if (n < 4) continue;
        struct damage *d = &dmg[ndmg++];
        memset(d, 0, sizeof *d);
        d->ts = ts;
        d->stream = !strcmp(stream, "video");
        d->damaged = pk > 0 || rows > 0;
        for (char *p = ranges; *p;) {
            unsigned a, b;
            int used;
            if (sscanf(p, "%u-%u%n", &a, &b, &used) != 2) break;
            for (unsigned r = a; r <= b && r < H; r++) d->rows[r] = 1;
            p += used;
            if (*p == ',') p++;
        }
    }
    fclose(f);
}

static const struct damage *damage_of(int stream, uint32_t ts)
{
    for (int i = 0; i < ndmg; i++)
        if (dmg[i].stream == stream && dmg[i].ts == ts) return &dmg[i];
    return NULL;
}

static const struct frame *find(const struct frame *v, int n, uint32_t ts)
{
    for (int i = 0; i < n; i++) if (v[i].ts == ts) return &v[i];
    return NULL;
}

/* bpp 2 = depth (none = 2047), 1 = Bayer (none = 0). */
static void compare(int stream, const struct frame *ov, int on, const struct frame *tv, int tn, int bpp,
                    const char *hdr, int *matched, int *identical, int *clean_differ, int *dmg_ok_elsewhere,
                    int *dmg_marked, int *stale, int *damaged)
{
    size_t row = (size_t)W * bpp, n = row * H;
    static uint8_t a[W * H * 2], b[W * H * 2], tprev[W * H * 2];
    int have_prev = 0;
    for (int i = 0; i < tn; i++) {
        const struct frame *o = find(ov, on, tv[i].ts);
        if (!o) goto next;
        if (load(o->path, a, n, hdr) || load(tv[i].path, b, n, hdr)) goto next;
        (*matched)++;
        const struct damage *d = damage_of(stream, o->ts);
        int same = !memcmp(a, b, n);
        if (same) (*identical)++;
        if (!d || !d->damaged) {
            if (!same) {
                (*clean_differ)++;
                fprintf(stderr, "fk_compare: %s frame ts %u delivered clean by both but different\n",
                        stream ? "video" : "depth", o->ts);
            }
        } else {
            (*damaged)++;
            int rest_same = 1, marked = 1, is_stale = 0, any = 0;
            for (int y = 0; y < H; y++) {
                const uint8_t *ra = a + y * row, *rb = b + y * row;
                if (!d->rows[y]) { if (memcmp(ra, rb, row)) rest_same = 0; continue; }
                any = 1;
                /* wherever ours differs from libfreenect's in a damaged row, ours says "no reading" */
                for (size_t x = 0; x < row; x += (size_t)bpp) {
                    if (!memcmp(ra + x, rb + x, (size_t)bpp)) continue;
                    unsigned v = bpp == 2 ? (unsigned)(ra[x] | ra[x + 1] << 8) : ra[x];
                    if (v != (bpp == 2 ? 2047u : 0u)) marked = 0;
                }
            }
            /* stale = some damaged row of theirs is byte-identical to the previous frame's row */
            /* libfreenect leaves an earlier frame's bytes where packets were lost: a run of >= 64
             * depth values, inside our damaged span, equal to libfreenect's previous frame. The
             * synthetic scenes carry +-1 raw of noise per pixel and frame, so fresh data matches the
             * previous frame at about 1/3 of the pixels and a 64-long run by chance has p ~ 3^-64.
             * (Bayer frames have static backdrops, so only depth is judged.) */
            if (have_prev && bpp == 2) {
                for (int y = 0; y < H && !is_stale; y++) {
                    if (!d->rows[y]) continue;
                    const uint16_t *pa = (const uint16_t *)(a + y * row), *pb = (const uint16_t *)(b + y * row),
                                   *pp = (const uint16_t *)(tprev + y * row);
                    int run = 0;
                    for (int x = 0; x < W && !is_stale; x++) {
                        run = (pa[x] == 2047 && pb[x] != 2047 && pb[x] == pp[x]) ? run + 1 : 0;
                        if (run >= 64) is_stale = 1;
                    }
                }
            }
            if (rest_same) (*dmg_ok_elsewhere)++;
            if (marked && any) (*dmg_marked)++;
            if (is_stale) (*stale)++;
        }
    next:
        if (load(tv[i].path, tprev, n, hdr) == 0) have_prev = 1;
    }
}

int main(int argc, char **argv)
{
    if (argc != 3) { fprintf(stderr, "usage: fk_compare OURS THEIRS\n"); return 2; }
    if (scan(argv[1], &ours) || scan(argv[2], &theirs)) return 1;
    read_damage(argv[1]);
    int m[2] = { 0 }, id[2] = { 0 }, cd[2] = { 0 }, de[2] = { 0 }, dm[2] = { 0 }, st[2] = { 0 }, dg[2] = { 0 };
    compare(0, ours.d, ours.nd, theirs.d, theirs.nd, 2, "P5 640 480 65535\n", &m[0], &id[0], &cd[0], &de[0], &dm[0], &st[0], &dg[0]);
    compare(1, ours.b, ours.nb, theirs.b, theirs.nb, 1, "P5 640 480 255\n", &m[1], &id[1], &cd[1], &de[1], &dm[1], &st[1], &dg[1]);
    printf("depth_ours %d\ndepth_theirs %d\ndepth_matched %d\ndepth_identical %d\n", ours.nd, theirs.nd, m[0], id[0]);
    printf("bayer_ours %d\nbayer_theirs %d\nbayer_matched %d\nbayer_identical %d\n", ours.nb, theirs.nb, m[1], id[1]);
    printf("damaged_ours %d\nclean_differ %d\ndamaged_rows_clean_elsewhere %d\ndamaged_rows_marked %d\ntheirs_stale %d\n",
           dg[0] + dg[1], cd[0] + cd[1], de[0] + de[1], dm[0] + dm[1], st[0] + st[1]);
    return 0;
}
