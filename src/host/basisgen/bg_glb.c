/* SPDX-License-Identifier: Apache-2.0 */
/* bg_glb.c — .glb writer (see bg_glb.h). Host tool: the JSON and BIN chunks are built in heap
 * buffers, then written header first. */
#include "basisgen/bg_glb.h"
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/bytes.h"
#include "core/log.h"

#define GLB_MAGIC 0x46546C67u      /* "glTF" */
#define CHUNK_JSON 0x4E4F534Au     /* "JSON" */
#define CHUNK_BIN 0x004E4942u      /* "BIN\0" */
#define GL_FLOAT 5126
#define GL_UNSIGNED_SHORT 5123
#define GL_ARRAY_BUFFER 34962
#define GL_ELEMENT_ARRAY_BUFFER 34963

struct sbuf {
    char *p;
    size_t len, cap;
    int err;
};

static void sb_put(struct sbuf *s, const void *d, size_t n)
{
    if (s->err) return;
    if (s->len + n > s->cap) {
        size_t c = s->cap ? s->cap * 2 : 65536;
        while (c < s->len + n) c *= 2;
        char *q = realloc(s->p, c);
        if (!q) { s->err = -ENOMEM; return; }
        s->p = q;
        s->cap = c;
    }
    memcpy(s->p + s->len, d, n);
    s->len += n;
}

static void sb_printf(struct sbuf *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void sb_printf(struct sbuf *s, const char *fmt, ...)
{
    char tmp[512];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    if (n < 0 || n >= (int)sizeof tmp) { s->err = -EOVERFLOW; return; }
    sb_put(s, tmp, (size_t)n);
}

static void put_u32(struct sbuf *s, uint32_t v)
{
    uint8_t b[4];
    avb_put_le32(b, v);
    sb_put(s, b, 4);
}

/* Appends n float VEC3 to bin (one bufferView), and the accessor JSON (with exact float32 min/max). */
static void vec3_accessor(struct sbuf *bin, struct sbuf *views, struct sbuf *acc, int *nview, const float *v, int n,
                          int target, const char *name)
{
    float mn[3] = { INFINITY, INFINITY, INFINITY }, mx[3] = { -INFINITY, -INFINITY, -INFINITY };
    for (int i = 0; i < n * 3; i++) {
        mn[i % 3] = fminf(mn[i % 3], v[i]);
        mx[i % 3] = fmaxf(mx[i % 3], v[i]);
    }
    sb_printf(views, "%s{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%d,\"target\":%d}", *nview ? "," : "",
              bin->len, n * 12, target);
    sb_put(bin, v, (size_t)n * 12);     /* little-endian host */
    sb_printf(acc, "%s{\"bufferView\":%d,\"componentType\":%d,\"count\":%d,\"type\":\"VEC3\","
              "\"min\":[%.9g,%.9g,%.9g],\"max\":[%.9g,%.9g,%.9g]", *nview ? "," : "", *nview, GL_FLOAT, n,
              (double)mn[0], (double)mn[1], (double)mn[2], (double)mx[0], (double)mx[1], (double)mx[2]);
    if (name) sb_printf(acc, ",\"name\":\"%s\"", name);
    sb_put(acc, "}", 1);
    (*nview)++;
}

int bg_glb_write(const struct blend_basis *b, bg_write_fn write, void *ctx)
{
    const int nv = b->n_vertices, nt = b->n_targets, ntri = b->n_triangles;
    struct sbuf bin = { 0 }, views = { 0 }, acc = { 0 }, js = { 0 }, out = { 0 };
    float *f = malloc(sizeof(float) * 3 * (size_t)nv);
    double *nrm = calloc((size_t)nv * 3, sizeof *nrm);
    int nview = 0, rc = -ENOMEM;
    if (!f || !nrm) goto done;
    for (int i = 0; i < nv * 3; i++) f[i] = (float)(b->neutral_mm_q10[i] / 1024.0 / 1000.0);
    vec3_accessor(&bin, &views, &acc, &nview, f, nv, GL_ARRAY_BUFFER, NULL);
    /* area-weighted vertex normals of the neutral */
    for (int t = 0; t < ntri; t++) {
        const uint16_t *tr = b->triangles + t * 3;
        const float *a = f + tr[0] * 3, *p1 = f + tr[1] * 3, *p2 = f + tr[2] * 3;
        double e1[3], e2[3];
        for (int k = 0; k < 3; k++) { e1[k] = p1[k] - a[k]; e2[k] = p2[k] - a[k]; }
        double c[3] = { e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0] };
        for (int q = 0; q < 3; q++)
            for (int k = 0; k < 3; k++) nrm[tr[q] * 3 + k] += c[k];
    }
    float *fn = malloc(sizeof(float) * 3 * (size_t)nv);
    if (!fn) goto done;
    for (int i = 0; i < nv; i++) {
        double l = sqrt(nrm[i * 3] * nrm[i * 3] + nrm[i * 3 + 1] * nrm[i * 3 + 1] + nrm[i * 3 + 2] * nrm[i * 3 + 2]);
        for (int k = 0; k < 3; k++) fn[i * 3 + k] = l > 0 ? (float)(nrm[i * 3 + k] / l) : (k == 2 ? 1.0f : 0.0f);
    }
    vec3_accessor(&bin, &views, &acc, &nview, fn, nv, GL_ARRAY_BUFFER, NULL);
    free(fn);
    /* indices: one view, padded to 4 bytes */
    sb_printf(&views, ",{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%d,\"target\":%d}", bin.len, ntri * 6,
              GL_ELEMENT_ARRAY_BUFFER);
    sb_put(&bin, b->triangles, (size_t)ntri * 6);
    while (bin.len % 4) sb_put(&bin, "", 1);
    sb_printf(&acc, ",{\"bufferView\":%d,\"componentType\":%d,\"count\":%d,\"type\":\"SCALAR\"}", nview, GL_UNSIGNED_SHORT,
              ntri * 3);
    nview++;
    for (int t = 0; t < nt; t++) {
        const int16_t *dv = b->dv_mm_q10 + (long)t * nv * 3;
        for (int i = 0; i < nv * 3; i++) f[i] = (float)(dv[i] / 1024.0 / 1000.0);
        vec3_accessor(&bin, &views, &acc, &nview, f, nv, GL_ARRAY_BUFFER, b->names[t]);
    }
    sb_printf(&js, "{\"asset\":{\"version\":\"2.0\",\"generator\":\"avatarbox basis (MediaPipe canonical face, Apache-2.0)\"},"
              "\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0,\"name\":\"face\"}],"
              "\"meshes\":[{\"name\":\"face\",\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1},\"indices\":2,"
              "\"mode\":4,\"targets\":[");
    for (int t = 0; t < nt; t++) sb_printf(&js, "%s{\"POSITION\":%d}", t ? "," : "", 3 + t);
    sb_printf(&js, "]}],\"weights\":[");
    for (int t = 0; t < nt; t++) sb_printf(&js, "%s0", t ? "," : "");
    sb_printf(&js, "],\"extras\":{\"targetNames\":[");
    for (int t = 0; t < nt; t++) sb_printf(&js, "%s\"%s\"", t ? "," : "", b->names[t]);
    sb_printf(&js, "]}}],\"accessors\":[");
    sb_put(&js, acc.p, acc.len);
    sb_printf(&js, "],\"bufferViews\":[");
    sb_put(&js, views.p, views.len);
    sb_printf(&js, "],\"buffers\":[{\"byteLength\":%zu}]}", bin.len);
    while (js.len % 4) sb_put(&js, " ", 1);
    rc = bin.err ? bin.err : views.err ? views.err : acc.err ? acc.err : js.err;
    if (rc) goto done;
    put_u32(&out, GLB_MAGIC);
    put_u32(&out, 2);
    put_u32(&out, (uint32_t)(12 + 8 + js.len + 8 + bin.len));
    put_u32(&out, (uint32_t)js.len);
    put_u32(&out, CHUNK_JSON);
    rc = out.err;
    if (!rc) rc = write(ctx, out.p, out.len);
    if (!rc) rc = write(ctx, js.p, js.len);
    out.len = 0;
    put_u32(&out, (uint32_t)bin.len);
    put_u32(&out, CHUNK_BIN);
    if (!rc) rc = out.err;
    if (!rc) rc = write(ctx, out.p, out.len);
    if (!rc) rc = write(ctx, bin.p, bin.len);
done:
    free(f);
    free(nrm);
    free(bin.p);
    free(views.p);
    free(acc.p);
    free(js.p);
    free(out.p);
    return rc;
}

static int file_write(void *ctx, const void *d, size_t n)
{
    return fwrite(d, 1, n, ctx) == n ? 0 : -EIO;
}

int bg_glb_write_file(const struct blend_basis *b, const char *path)
{
    FILE *fp = fopen(path, "wb");
    if (!fp) {
        LOG_E("basisgen", "%s: %s", path, strerror(errno));
        return -errno;
    }
    int rc = bg_glb_write(b, file_write, fp);
    if (fclose(fp) && !rc) rc = -EIO;
    if (rc) LOG_E("basisgen", "%s: writing the .glb failed (%d)", path, rc);
    return rc;
}
