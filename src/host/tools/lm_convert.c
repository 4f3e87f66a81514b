/* SPDX-License-Identifier: Apache-2.0 */
/* lm_convert — build-time converter: dlib's shape_predictor_68_face_landmarks.dat (dlib
 * serialisation, no header) -> avatarbox landmark blob(s) (src/landmarks/lm_blob.h).
 *
 *   lm_convert [--float] IN.dat OUT.bin
 * Without --float: the compact fixed-point blob (product, build/models/lm68.bin); with --float: the
 * reference blob that adds the float section (tests and benchmarks, build/models/lm68_ref.bin).
 * Writes OUT.tmp and renames it to OUT. On stderr: a progress bar while it runs when stderr is a
 * terminal (core/progress.h), then one summary line (input, output, model counts, time); errors
 * name the byte offset and the field. Format facts (our own parser, written from the format description, not dlib's code):
 *   int: control byte (bit 7 sign, low nibble = N payload bytes 1..8, bits 0x70 zero), then the
 *        magnitude little-endian.  float: int64 mantissa, int16 exponent, value = m * 2^e
 *        (exponents 32000/32001/32002 = +inf/-inf/NaN).  vector: unsigned count, elements.
 *        matrix<float,0,1>: long -rows, long -cols, elements row-major.
 *   shape_predictor: int version (1), matrix initial_shape, vector<vector<tree>> forests,
 *        vector<vector<ulong>> anchor_idx, vector<vector<vector<float,2>>> deltas.
 *   tree: vector<split{ulong idx1, ulong idx2, float thresh}> splits, vector<matrix> leaf_values. */
#include "landmarks/lm_blob.h"
#include "core/clock.h"
#include "core/log.h"
#include "core/progress.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct rd {
    FILE *f;
    const char *path;
    uint8_t buf[1 << 16];
    size_t pos, len;
    uint64_t off, total;
    const char *field;
    int err;
    struct avb_progress prog;
};

static void tick(struct rd *r) { avb_progress_set(&r->prog, "parse", r->off, r->total); }

static int fail(struct rd *r, const char *what)
{
    avb_progress_end(&r->prog);
    if (!r->err)
        fprintf(stderr, "lm_convert: %s: offset %llu: field %s: %s\n", r->path,
                (unsigned long long)r->off, r->field, what);
    r->err = -EBADMSG;
    return r->err;
}

static int get_byte(struct rd *r, uint8_t *b)
{
    if (r->pos == r->len) {
        r->len = fread(r->buf, 1, sizeof r->buf, r->f);
        r->pos = 0;
        if (r->len == 0)
            return fail(r, "unexpected end of file (truncated model?)");
    }
    *b = r->buf[r->pos++];
    r->off++;
    return 0;
}

/* dlib's packed integer; is_signed selects the sign-bit rule; bytes limits N (sizeof the type). */
static int get_int(struct rd *r, int is_signed, int bytes, int64_t *v)
{
    uint8_t ctrl, b;
    if (get_byte(r, &ctrl))
        return r->err;
    if (ctrl & 0x70)
        return fail(r, "integer control byte has bits 0x70 set (not dlib binary serialisation)");
    int neg = (ctrl & 0x80) != 0, n = ctrl & 0x0F;
    if (neg && !is_signed)
        return fail(r, "negative value for an unsigned field");
    if (n < 1 || n > bytes)
        return fail(r, "integer byte count out of range");
    uint64_t mag = 0;
    for (int i = 0; i < n; i++) {
        if (get_byte(r, &b))
            return r->err;
        mag |= (uint64_t)b << (8 * i);
    }
    if (mag > (uint64_t)INT64_MAX)
        return fail(r, "integer magnitude too large");
    *v = neg ? -(int64_t)mag : (int64_t)mag;
    return 0;
}

static int get_float(struct rd *r, float *out)
{
    int64_t m, e;
    if (get_int(r, 1, 8, &m) || get_int(r, 1, 2, &e))
        return r->err;
    if (e == 32000 || e == 32001 || e == 32002)
        return fail(r, "infinite or NaN value in the model");
    if (m > (1 << 24) || m < -(1 << 24))
        return fail(r, "float mantissa wider than 24 bits (not a float field)");
    *out = (float)ldexp((double)m, (int)e);
    return 0;
}

static int get_count(struct rd *r, const char *field, int64_t expect, int64_t *n)
{
    r->field = field;
    if (get_int(r, 0, 8, n))
        return r->err;
    if (expect >= 0 && *n != expect) {
        char msg[96];
        snprintf(msg, sizeof msg, "count %lld, expected %lld", (long long)*n, (long long)expect);
        return fail(r, msg);
    }
    if (*n < 1 || *n > 1000000)
        return fail(r, "count out of range");
    return 0;
}

static int get_matrix(struct rd *r, const char *field, int64_t rows, float *dst)
{
    int64_t nr, nc;
    r->field = field;
    if (get_int(r, 1, 8, &nr) || get_int(r, 1, 8, &nc))
        return r->err;
    if (nr >= 0 || nc >= 0)
        return fail(r, "old-style matrix header (positive sizes) not supported");
    if (-nc != 1 || (rows >= 0 && -nr != rows))
        return fail(r, "matrix is not a column of the expected length");
    for (int64_t i = 0; i < -nr; i++)
        if (get_float(r, &dst[i]))
            return r->err;
    return 0;
}

struct model {
    int points, cascades, trees, depth, pool;
    float *mean, *delta, *thr, *leaf;
    uint32_t *anchor, *split;
};

static int parse(struct rd *r, struct model *md)
{
    int64_t v, n;
    float mean_buf[2 * 255];
    r->field = "version";
    if (get_int(r, 1, 4, &v))
        return r->err;
    if (v != 1)
        return fail(r, "shape_predictor version is not 1");
    int64_t nr, nc;
    r->field = "initial_shape";
    if (get_int(r, 1, 8, &nr) || get_int(r, 1, 8, &nc))
        return r->err;
    if (nc != -1 || nr > -2 || nr < -510 || (nr & 1))
        return fail(r, "initial_shape must be a column of 2*P floats, P <= 255");
    md->points = (int)(-nr / 2);
    for (int i = 0; i < -nr; i++)
        if (get_float(r, &mean_buf[i]))
            return r->err;
    if (get_count(r, "forests", -1, &n))
        return r->err;
    if (n > LM_MAX_CASCADES)
        return fail(r, "too many cascades");
    md->cascades = (int)n;
    const int P2 = 2 * md->points;
    for (int c = 0; c < md->cascades; c++) {
        if (get_count(r, "forests[c] (trees)", c ? md->trees : -1, &n))
            return r->err;
        if (n > LM_MAX_TREES)
            return fail(r, "too many trees per cascade");
        md->trees = (int)n;
        for (int t = 0; t < md->trees; t++) {
            int64_t ns, nl;
            if (get_count(r, "tree.splits", c || t ? (1 << md->depth) - 1 : -1, &ns))
                return r->err;
            if (!c && !t) {
                int d = 0;
                while (d < LM_MAX_DEPTH && ((int64_t)1 << d) - 1 < ns)
                    d++;
                if (((int64_t)1 << d) - 1 != ns)
                    return fail(r, "tree is not complete (splits != 2^depth - 1) or too deep");
                md->depth = d;
                md->mean = malloc(sizeof(float) * P2);
                md->split = malloc(sizeof(uint32_t) * 2 * md->cascades * md->trees * ns);
                md->thr = malloc(sizeof(float) * md->cascades * md->trees * ns);
                md->leaf = malloc(sizeof(float) * (size_t)md->cascades * md->trees * (ns + 1) * P2);
                if (!md->mean || !md->split || !md->thr || !md->leaf)
                    return fail(r, "out of memory");
                memcpy(md->mean, mean_buf, sizeof(float) * P2);
            }
            size_t base = ((size_t)c * md->trees + t) * ns;
            for (int64_t i = 0; i < ns; i++) {
                r->field = "split.idx1/idx2/thresh";
                if (get_int(r, 0, 8, &v))
                    return r->err;
                md->split[2 * (base + i)] = (uint32_t)(v > 0xFFFFFFFF ? 0xFFFFFFFF : v);
                if (get_int(r, 0, 8, &v))
                    return r->err;
                md->split[2 * (base + i) + 1] = (uint32_t)(v > 0xFFFFFFFF ? 0xFFFFFFFF : v);
                if (get_float(r, &md->thr[base + i]))
                    return r->err;
            }
            if (get_count(r, "tree.leaf_values", ns + 1, &nl))
                return r->err;
            size_t lbase = ((size_t)c * md->trees + t) * nl * P2;
            for (int64_t l = 0; l < nl; l++)
                if (get_matrix(r, "leaf_values[l]", P2, md->leaf + lbase + l * P2))
                    return r->err;
            tick(r);
        }
    }
    if (get_count(r, "anchor_idx", md->cascades, &n))
        return r->err;
    for (int c = 0; c < md->cascades; c++) {
        if (get_count(r, "anchor_idx[c]", c ? md->pool : -1, &n))
            return r->err;
        if (!c) {
            if (n > LM_MAX_POOL)
                return fail(r, "feature pool too large");
            md->pool = (int)n;
            md->anchor = malloc(sizeof(uint32_t) * md->cascades * md->pool);
            md->delta = malloc(sizeof(float) * 2 * md->cascades * md->pool);
            if (!md->anchor || !md->delta)
                return fail(r, "out of memory");
        }
        for (int k = 0; k < md->pool; k++) {
            if (get_int(r, 0, 8, &v))
                return r->err;
            md->anchor[c * md->pool + k] = (uint32_t)(v > 0xFFFFFFFF ? 0xFFFFFFFF : v);
        }
    }
    if (get_count(r, "deltas", md->cascades, &n))
        return r->err;
    for (int c = 0; c < md->cascades; c++) {
        if (get_count(r, "deltas[c]", md->pool, &n))
            return r->err;
        r->field = "deltas[c][k] (x, y)";
        for (int k = 0; k < 2 * md->pool; k++)
            if (get_float(r, &md->delta[2 * c * md->pool + k]))
                return r->err;
    }
    tick(r);
    uint8_t extra;
    r->field = "end of file";
    if (r->pos < r->len || fread(&extra, 1, 1, r->f) == 1)
        return fail(r, "trailing bytes after the shape_predictor");
    return 0;
}

int main(int argc, char **argv)
{
    const char *in = NULL, *out = NULL;
    int with_float = 0, bad = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--float"))
            with_float = 1;
        else if (!in)
            in = argv[i];
        else if (!out)
            out = argv[i];
        else
            bad = 1;
    }
    if (!in || !out || bad) {
        fprintf(stderr, "usage: lm_convert [--float] IN.dat OUT.bin\n");
        return 2;
    }
    static struct rd r;
    uint64_t t0 = avb_now_ns();
    r.path = in;
    r.field = "file";
    avb_progress_init(&r.prog, stderr);
    r.f = fopen(in, "rb");
    if (!r.f) {
        fprintf(stderr, "lm_convert: %s: %s (install Debian package libdlib-data)\n", in, strerror(errno));
        return 1;
    }
    fseek(r.f, 0, SEEK_END);
    r.total = (uint64_t)ftell(r.f);
    fseek(r.f, 0, SEEK_SET);
    struct model md;
    memset(&md, 0, sizeof md);
    int rc = parse(&r, &md);
    fclose(r.f);
    char tmp[4096];
    if (rc == 0 && snprintf(tmp, sizeof tmp, "%s.tmp", out) >= (int)sizeof tmp) {
        fprintf(stderr, "lm_convert: %s: path too long\n", out);
        rc = -ENAMETOOLONG;
    }
    if (rc == 0) {
        struct lm_blob_src s = {
            .points = md.points, .cascades = md.cascades, .trees = md.trees, .depth = md.depth,
            .pool = md.pool, .mean = md.mean, .anchor = md.anchor, .delta = md.delta,
            .split_idx = md.split, .split_thr = md.thr, .leaf = md.leaf,
        };
        rc = lm_blob_write(tmp, &s, with_float, &r.prog);
        avb_progress_end(&r.prog);
        if (rc)
            fprintf(stderr, "lm_convert: writing %s failed (%s)\n", tmp, strerror(-rc));
        else if (rename(tmp, out) != 0) {
            fprintf(stderr, "lm_convert: rename %s to %s: %s\n", tmp, out, strerror(errno));
            remove(tmp);
            rc = -EIO;
        }
    }
    if (rc == 0) {
        FILE *o = fopen(out, "rb");
        long ob = -1;
        if (o && fseek(o, 0, SEEK_END) == 0) ob = ftell(o);
        if (o) fclose(o);
        fprintf(stderr, "lm_convert: %s (%.1f MB) -> %s (%.1f MB%s): %d points, %d cascades x %d trees, depth %d, "
                "pool %d, in %.1f s\n", in, r.total / 1e6, out, ob / 1e6, with_float ? ", with the float section" : "",
                md.points, md.cascades, md.trees, md.depth, md.pool, (avb_now_ns() - t0) / 1e9);
    }
    free(md.mean); free(md.delta); free(md.thr); free(md.leaf); free(md.anchor); free(md.split);
    return rc ? 1 : 0;
}
