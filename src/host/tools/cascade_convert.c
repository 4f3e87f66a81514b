/* SPDX-License-Identifier: Apache-2.0 */
/* cascade_convert — build-time converter: OpenCV cascade XML (new "opencv-cascade-classifier"
 * format, BOOST stages, HAAR features, ordered trees) -> fixed-point blob (src/detect/det_blob.h).
 *
 *   cascade_convert IN.xml OUT.bin      one summary line on stderr (a progress bar before it on a terminal)
 *
 * The XML reader is a small one of our own: elements, text, comments, <?...?> and attributes
 * (ignored); entities are not needed by these files. Errors name the file, line and field.
 * Refused with a clear message: old-format cascades (no <stageType>), HOG features, Haar
 * cascades with categorical nodes or LBP ones without 256 categories, tilted features,
 * non-integer rectangle weights and values outside the blob's Q ranges. Runs at build time only, so it uses malloc and stdio. */
#include "detect/det_blob.h"
#include "core/progress.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct xnode {
    char name[40];
    int line;
    char *text; /* concatenated character data directly inside this element (may be NULL) */
    size_t text_len;
    struct xnode *child, *last, *next, *parent;
};

static const char *g_path;
static struct avb_progress g_prog;   /* the stages, drawn on a terminal only */
static char g_summary[256];          /* what was converted, for the one summary line */

#define FAIL(line, ...) do { avb_progress_end(&g_prog); fprintf(stderr, "cascade_convert: %s:%d: ", g_path, (line)); \
    fprintf(stderr, __VA_ARGS__); fputc('\n', stderr); return -EINVAL; } while (0)

static void text_append(struct xnode *n, const char *s, size_t len)
{
    char *t = realloc(n->text, n->text_len + len + 1);
    if (!t) { perror("cascade_convert: realloc"); exit(1); }
    memcpy(t + n->text_len, s, len);
    n->text_len += len;
    t[n->text_len] = 0;
    n->text = t;
}

/* Parses the whole document into a tree under a synthetic root. */
static int xml_parse(char *buf, struct xnode *root)
{
    struct xnode *cur = root;
    char *p = buf;
    int line = 1;
    while (*p) {
        if (*p != '<') {
            char *s = p;
            while (*p && *p != '<') { line += *p == '\n'; p++; }
            text_append(cur, s, (size_t)(p - s));
            continue;
        }
        if (!strncmp(p, "<!--", 4)) {
            char *e = strstr(p + 4, "-->");
            if (!e) FAIL(line, "unterminated comment");
            for (char *q = p; q < e; q++) line += *q == '\n';
            p = e + 3;
            continue;
        }
        if (p[1] == '?' || p[1] == '!') {
            char *e = strchr(p, '>');
            if (!e) FAIL(line, "unterminated declaration");
            for (char *q = p; q < e; q++) line += *q == '\n';
            p = e + 1;
            continue;
        }
        char *e = strchr(p, '>');
        if (!e) FAIL(line, "unterminated tag");
        int closing = p[1] == '/';
        int selfclose = e[-1] == '/';
        char *ns = p + 1 + closing;
        size_t nl = strcspn(ns, " \t\r\n/>");
        if (nl == 0 || nl >= sizeof root->name) FAIL(line, "bad tag name");
        if (closing) {
            if (cur == root || strncmp(cur->name, ns, nl) || cur->name[nl])
                FAIL(line, "closing tag </%.*s> does not match <%s>", (int)nl, ns, cur->name);
            cur = cur->parent;
        } else {
            struct xnode *n = calloc(1, sizeof *n);
            if (!n) { perror("cascade_convert: calloc"); exit(1); }
            memcpy(n->name, ns, nl);
            n->line = line;
            n->parent = cur;
            if (cur->last) cur->last->next = n; else cur->child = n;
            cur->last = n;
            if (!selfclose) cur = n;
        }
        for (char *q = p; q < e; q++) line += *q == '\n';
        p = e + 1;
    }
    if (cur != root) FAIL(cur->line, "element <%s> is never closed", cur->name);
    return 0;
}

static struct xnode *xchild(const struct xnode *n, const char *name)
{
    for (struct xnode *c = n ? n->child : NULL; c; c = c->next)
        if (!strcmp(c->name, name)) return c;
    return NULL;
}

static int xcount(const struct xnode *n)
{
    int k = 0;
    for (struct xnode *c = n ? n->child : NULL; c; c = c->next) k++;
    return k;
}

/* Reads up to max numbers from the element's text; returns how many or -EINVAL. */
static int xnumbers(const struct xnode *n, const char *field, double *out, int max)
{
    const char *s = n->text ? n->text : "";
    int k = 0;
    for (;;) {
        while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n') s++;
        if (!*s) break;
        char *end;
        double v = strtod(s, &end);
        if (end == s) FAIL(n->line, "%s: not a number near \"%.12s\"", field, s);
        if (k == max) FAIL(n->line, "%s: more than %d numbers", field, max);
        out[k++] = v;
        s = end;
    }
    return k;
}

static int xint(const struct xnode *parent, const char *name, long *out)
{
    struct xnode *n = xchild(parent, name);
    double v;
    if (!n) FAIL(parent->line, "<%s> has no <%s>", parent->name, name);
    if (xnumbers(n, name, &v, 1) != 1 || v != floor(v)) FAIL(n->line, "<%s> is not one integer", name);
    *out = (long)v;
    return 0;
}

static int xstring_is(const struct xnode *parent, const char *name, const char *want)
{
    struct xnode *n = xchild(parent, name);
    if (!n) FAIL(parent->line, "<%s> has no <%s> (old-format cascade? only the new format is read)",
                 parent->name, name);
    const char *s = n->text ? n->text : "";
    while (*s == ' ' || *s == '\n') s++;
    size_t l = strlen(want);
    if (strncmp(s, want, l) || (s[l] && s[l] != ' ' && s[l] != '\n'))
        FAIL(n->line, "<%s> is \"%s\", only %s is supported", name, s, want);
    return 0;
}

static int32_t q_round(double v, int frac) { return (int32_t)llround(v * (double)(1 << frac)); }

struct out_buf { uint8_t *p; size_t len, cap; };

static void put32(struct out_buf *b, uint32_t v)
{
    if (b->len + 4 > b->cap) {
        b->cap = b->cap ? b->cap * 2 : 65536;
        b->p = realloc(b->p, b->cap);
        if (!b->p) { perror("cascade_convert: realloc"); exit(1); }
    }
    det_wr32(b->p + b->len, v);
    b->len += 4;
}

static void fill_header(uint32_t *hdr, long win_w, long win_h, int ns, uint32_t n_trees, uint32_t n_nodes,
                        uint32_t n_leaves, int nf, uint32_t flags, uint32_t cat_words, size_t payload)
{
    memset(hdr, 0, DET_H_WORDS * sizeof *hdr);
    hdr[DET_H_MAGIC] = DET_BLOB_MAGIC;
    hdr[DET_H_VERSION] = DET_BLOB_VERSION;
    hdr[DET_H_HDR_BYTES] = DET_BLOB_HDR_BYTES;
    hdr[DET_H_WIN_W] = (uint32_t)win_w;
    hdr[DET_H_WIN_H] = (uint32_t)win_h;
    hdr[DET_H_STAGES] = (uint32_t)ns;
    hdr[DET_H_TREES] = n_trees;
    hdr[DET_H_NODES] = n_nodes;
    hdr[DET_H_LEAVES] = n_leaves;
    hdr[DET_H_FEATURES] = (uint32_t)nf;
    hdr[DET_H_FLAGS] = flags;
    hdr[DET_H_LEAF_FRAC] = DET_BLOB_LEAF_FRAC;
    hdr[DET_H_NODE_FRAC] = DET_BLOB_NODE_FRAC;
    hdr[DET_H_PAYLOAD] = (uint32_t)payload;
    hdr[DET_H_CAT_WORDS] = cat_words;
}

/* LBP features: one <rect> x y w h, the cell of a 3x3 grid that must fit the window. */
static int convert_lbp_features(const struct xnode *feats, int nf, long win_w, long win_h, uint32_t *hdr,
                                struct out_buf *pay, struct out_buf *subsets, int ns, uint32_t n_trees,
                                uint32_t n_nodes, uint32_t n_leaves, double worst_sum)
{
    int fi = 0;
    for (struct xnode *f = feats->child; f; f = f->next, fi++) {
        struct xnode *r = xchild(f, "rect");
        double v[4];
        if (!r) FAIL(f->line, "feature %d: no <rect>", fi);
        if (xnumbers(r, "rect", v, 4) != 4) FAIL(r->line, "feature %d: want x y w h", fi);
        if (v[0] < 0 || v[1] < 0 || v[2] < 1 || v[3] < 1 || v[0] + 3 * v[2] > win_w || v[1] + 3 * v[3] > win_h)
            FAIL(r->line, "feature %d: 3x3 cells of %gx%g at %g,%g leave the %ldx%ld window", fi, v[2], v[3], v[0],
                 v[1], win_w, win_h);
        put32(pay, 1);
        put32(pay, 0);
        put32(pay, (uint32_t)v[0] | (uint32_t)v[1] << 8 | (uint32_t)v[2] << 16 | (uint32_t)v[3] << 24);
        put32(pay, 0);
        for (int k = 0; k < 2; k++) { put32(pay, 0); put32(pay, 0); }
    }
    for (size_t i = 0; i < subsets->len; i += 4) put32(pay, det_rd32(subsets->p + i));
    free(subsets->p);
    fill_header(hdr, win_w, win_h, ns, n_trees, n_nodes, n_leaves, nf, DET_BLOB_FLAG_LBP, DET_BLOB_LBP_WORDS,
                pay->len);
    snprintf(g_summary, sizeof g_summary, "LBP %ldx%ld window, %d stages, %u trees, %u nodes, %d features, "
             "largest stage sum %.2f", win_w, win_h, ns, n_trees, n_nodes, nf, worst_sum);
    return 0;
}

/* Writes the payload sections in order and fills hdr[]. */
static int convert(const struct xnode *casc, uint32_t *hdr, struct out_buf *pay)
{
    long win_w, win_h, max_cat, nstages_decl;
    int rc;
    if ((rc = xstring_is(casc, "stageType", "BOOST"))) return rc;
    struct xnode *ftn = xchild(casc, "featureType");
    int lbp = ftn && ftn->text && strstr(ftn->text, "LBP") != NULL;
    if (!lbp && (rc = xstring_is(casc, "featureType", "HAAR"))) return rc;
    const int cat_words = lbp ? (int)DET_BLOB_LBP_WORDS : 0, nstep = 3 + (lbp ? cat_words : 1);
    if ((rc = xint(casc, "width", &win_w)) || (rc = xint(casc, "height", &win_h))) return rc;
    if (win_w < 4 || win_h < 4 || win_w > 64 || win_h > 64)
        FAIL(casc->line, "window %ldx%ld outside 4..64", win_w, win_h);
    struct xnode *fp = xchild(casc, "featureParams");
    if (!fp) FAIL(casc->line, "no <featureParams>");
    if ((rc = xint(fp, "maxCatCount", &max_cat))) return rc;
    if (!lbp && max_cat != 0) FAIL(fp->line, "maxCatCount %ld: a Haar cascade must have ordered nodes", max_cat);
    if (lbp && max_cat != 256) FAIL(fp->line, "maxCatCount %ld: an LBP cascade needs 256 categories", max_cat);
    if ((rc = xint(casc, "stageNum", &nstages_decl))) return rc;
    struct xnode *stages = xchild(casc, "stages"), *feats = xchild(casc, "features");
    if (!stages || !feats) FAIL(casc->line, "no <stages> or <features>");
    int ns = xcount(stages), nf = xcount(feats);
    if (ns != nstages_decl) FAIL(stages->line, "stageNum says %ld, <stages> has %d", nstages_decl, ns);
    if (ns < 1 || nf < 1) FAIL(stages->line, "empty cascade");

    /* Pass 1: stages and trees; node and leaf records are collected in side buffers. */
    struct out_buf trees = { 0 }, nodes = { 0 }, leaves = { 0 }, subsets = { 0 };
    uint32_t n_trees = 0, n_nodes = 0, n_leaves = 0, si = 0;
    double worst_sum = 0;
    for (struct xnode *st = stages->child; st; st = st->next, si++) {
        struct xnode *thr = xchild(st, "stageThreshold"), *weak = xchild(st, "weakClassifiers");
        double t;
        if (!thr || !weak) FAIL(st->line, "stage %u: no <stageThreshold> or <weakClassifiers>", si);
        if (xnumbers(thr, "stageThreshold", &t, 1) != 1) FAIL(thr->line, "stage %u: bad threshold", si);
        double t_eps = (double)((float)t - 1e-5f); /* OpenCV: (float)threshold - THRESHOLD_EPS 1e-5f */
        int nt = xcount(weak);
        if (nt < 1) FAIL(weak->line, "stage %u has no weak classifiers", si);
        double stage_max = 0;
        for (struct xnode *w = weak->child; w; w = w->next) {
            struct xnode *in = xchild(w, "internalNodes"), *lv = xchild(w, "leafValues");
            double nv[11 * 64], lvv[65];
            if (!in || !lv) FAIL(w->line, "stage %u: weak classifier without internalNodes/leafValues", si);
            int k = xnumbers(in, "internalNodes", nv, nstep * 64);
            if (k < 0) return k;
            if (k == 0 || k % nstep) FAIL(in->line, "internalNodes: %d numbers, want %d per node", k, nstep);
            int nn = k / nstep;
            int nl = xnumbers(lv, "leafValues", lvv, 65);
            if (nl < 0) return nl;
            if (nl != nn + 1) FAIL(lv->line, "leafValues: %d values for %d nodes, want %d", nl, nn, nn + 1);
            put32(&trees, (uint32_t)nn);
            for (int i = 0; i < nn; i++) {
                const double *q = nv + nstep * i;
                double l = q[0], r = q[1], f = q[2], th = lbp ? 0 : (float)q[3];
                if (l != floor(l) || r != floor(r) || f != floor(f) || f < 0 || f >= nf)
                    FAIL(in->line, "internalNodes node %d: bad child or feature index", i);
                if ((l > 0 && (l <= i || l >= nn)) || (r > 0 && (r <= i || r >= nn)) ||
                    (l <= 0 && -l > nn) || (r <= 0 && -r > nn))
                    FAIL(in->line, "internalNodes node %d: child index out of the tree", i);
                if (fabs(th) >= 7.99)
                    FAIL(in->line, "internalNodes node %d: threshold %g outside the Q28 range", i, th);
                put32(&nodes, (uint32_t)(int32_t)l);
                put32(&nodes, (uint32_t)(int32_t)r);
                put32(&nodes, (uint32_t)f);
                put32(&nodes, (uint32_t)q_round(th, DET_BLOB_NODE_FRAC));
                for (int j = 0; j < cat_words; j++) { /* signed 32-bit words in the XML */
                    if (q[3 + j] != floor(q[3 + j]) || q[3 + j] < -2147483648.0 || q[3 + j] > 4294967295.0)
                        FAIL(in->line, "internalNodes node %d: subset word %d is not a 32-bit integer", i, j);
                    put32(&subsets, (uint32_t)(int64_t)q[3 + j]);
                }
            }
            double lmax = 0;
            for (int i = 0; i < nl; i++) {
                double v = (float)lvv[i];
                if (fabs(v) > lmax) lmax = fabs(v);
                put32(&leaves, (uint32_t)q_round(v, DET_BLOB_LEAF_FRAC));
            }
            stage_max += lmax;
            n_nodes += (uint32_t)nn;
            n_leaves += (uint32_t)nl;
            n_trees++;
        }
        if (stage_max >= 511 || fabs(t_eps) >= 511)
            FAIL(st->line, "stage %u: sum range %g outside the Q22 range", si, stage_max);
        if (stage_max > worst_sum) worst_sum = stage_max;
        put32(pay, (uint32_t)q_round(t_eps, DET_BLOB_LEAF_FRAC));
        put32(pay, (uint32_t)nt);
        avb_progress_set(&g_prog, "stages", si + 1, (uint64_t)ns);
    }
    avb_progress_end(&g_prog);
    for (size_t i = 0; i < trees.len; i += 4) put32(pay, det_rd32(trees.p + i));
    for (size_t i = 0; i < nodes.len; i += 4) put32(pay, det_rd32(nodes.p + i));
    for (size_t i = 0; i < leaves.len; i += 4) put32(pay, det_rd32(leaves.p + i));
    free(trees.p); free(nodes.p); free(leaves.p);
    if (lbp) return convert_lbp_features(feats, nf, win_w, win_h, hdr, pay, &subsets, ns, n_trees, n_nodes,
                                         n_leaves, worst_sum);

    /* Features. */
    int fi = 0;
    for (struct xnode *f = feats->child; f; f = f->next, fi++) {
        struct xnode *rects = xchild(f, "rects"), *tilted = xchild(f, "tilted");
        if (!rects) FAIL(f->line, "feature %d: no <rects>", fi);
        if (tilted) {
            double tv;
            if (xnumbers(tilted, "tilted", &tv, 1) == 1 && tv != 0)
                FAIL(tilted->line, "feature %d is tilted: tilted features are not supported", fi);
        }
        int nr = xcount(rects);
        if (nr < 2 || nr > 3) FAIL(rects->line, "feature %d: %d rectangles, want 2 or 3", fi, nr);
        put32(pay, (uint32_t)nr);
        put32(pay, 0);
        int ri = 0;
        for (struct xnode *r = rects->child; r; r = r->next, ri++) {
            double v[5];
            if (xnumbers(r, "rect", v, 5) != 5) FAIL(r->line, "feature %d rect %d: want x y w h weight", fi, ri);
            if (v[0] < 0 || v[1] < 0 || v[2] < 1 || v[3] < 1 || v[0] + v[2] > win_w || v[1] + v[3] > win_h)
                FAIL(r->line, "feature %d rect %d lies outside the %ldx%ld window", fi, ri, win_w, win_h);
            if (v[4] != floor(v[4]) || fabs(v[4]) > 64)
                FAIL(r->line, "feature %d rect %d: weight %g is not a small integer", fi, ri, v[4]);
            put32(pay, (uint32_t)v[0] | (uint32_t)v[1] << 8 | (uint32_t)v[2] << 16 | (uint32_t)v[3] << 24);
            put32(pay, (uint32_t)(int32_t)v[4]);
        }
        for (; ri < 3; ri++) { put32(pay, 0); put32(pay, 0); }
    }
    fill_header(hdr, win_w, win_h, ns, n_trees, n_nodes, n_leaves, nf, 0, 0, pay->len);
    snprintf(g_summary, sizeof g_summary, "Haar %ldx%ld window, %d stages, %u trees, %u nodes, %d features, "
             "largest stage sum %.2f", win_w, win_h, ns, n_trees, n_nodes, nf, worst_sum);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: cascade_convert IN.xml OUT.bin\n");
        return 2;
    }
    g_path = argv[1];
    avb_progress_init(&g_prog, stderr);
    FILE *f = fopen(argv[1], "rb");
    if (!f) { fprintf(stderr, "cascade_convert: %s: %s\n", argv[1], strerror(errno)); return 1; }
    fseek(f, 0, SEEK_END);
    long sz = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)sz + 1);
    if (!buf || fread(buf, 1, (size_t)sz, f) != (size_t)sz) {
        fprintf(stderr, "cascade_convert: %s: read failed\n", argv[1]);
        return 1;
    }
    fclose(f);
    buf[sz] = 0;
    struct xnode root = { .name = "#root" };
    if (xml_parse(buf, &root)) return 1;
    struct xnode *casc = xchild(xchild(&root, "opencv_storage"), "cascade");
    if (!casc) {
        fprintf(stderr, "cascade_convert: %s: no <opencv_storage><cascade> (old-format cascade?)\n", argv[1]);
        return 1;
    }
    uint32_t hdr[DET_H_WORDS];
    struct out_buf pay = { 0 };
    if (convert(casc, hdr, &pay)) return 1;
    uint8_t hb[DET_BLOB_HDR_BYTES];
    for (int i = 0; i < DET_H_WORDS; i++) det_wr32(hb + 4 * i, hdr[i]);
    uint32_t crc = avb_crc32(0, hb, DET_BLOB_HDR_BYTES - 4);
    crc = avb_crc32(crc, pay.p, pay.len);
    det_wr32(hb + 4 * DET_H_CRC, crc);
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s.tmp", argv[2]);
    FILE *o = fopen(tmp, "wb");
    if (!o || fwrite(hb, 1, sizeof hb, o) != sizeof hb || fwrite(pay.p, 1, pay.len, o) != pay.len ||
        fclose(o)) {
        fprintf(stderr, "cascade_convert: %s: write failed: %s\n", tmp, strerror(errno));
        return 1;
    }
    if (rename(tmp, argv[2])) {
        fprintf(stderr, "cascade_convert: rename to %s: %s\n", argv[2], strerror(errno));
        return 1;
    }
    fprintf(stderr, "cascade_convert: %s -> %s (%zu bytes, crc32 %08x): %s\n", argv[1], argv[2], sizeof hb + pay.len, crc,
            g_summary);
    return 0;
}
