/* SPDX-License-Identifier: Apache-2.0 */
/* bg_mesh.c — decode the canonical face from the npm packages (see bg_mesh.h). Host tool. */
#include "basisgen/bg_mesh.h"
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/bytes.h"
#include "core/log.h"

#define MP_DIR "@mediapipe/face_mesh/"
#define GEOM_NAME "geometry_pipeline_metadata_landmarks.binarypb"
#define HUMAN_COORDS "@vladmandic/human/src/face/facemeshcoords.ts"

/* Reads a whole file (NUL-terminated) into malloc'd memory. */
static char *slurp(const char *dir, const char *name, size_t *len)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "rb");
    if (!f) {
        LOG_E("basisgen", "%s: %s (run src/tools/ensure-npm.sh)", path, strerror(errno));
        return NULL;
    }
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = n >= 0 ? malloc((size_t)n + 1) : NULL;
    if (!buf || fread(buf, 1, (size_t)n, f) != (size_t)n) {
        LOG_E("basisgen", "%s: read failed", path);
        free(buf);
        fclose(f);
        return NULL;
    }
    fclose(f);
    buf[n] = 0;
    *len = (size_t)n;
    return buf;
}

/* Finds the {"filename": ".../NAME", "start": S, "end": E} entry of the asset manifest. */
static int manifest_range(const char *js, const char *name, long *start, long *end)
{
    const char *p = strstr(js, name);
    if (!p) return -ENOENT;
    const char *s = strstr(p, "\"start\":"), *e = strstr(p, "\"end\":");
    if (!s || !e) return -EINVAL;
    *start = strtol(s + 8, NULL, 10);
    *end = strtol(e + 6, NULL, 10);
    return *end > *start ? 0 : -EINVAL;
}

static int pb_varint(const uint8_t **p, const uint8_t *end, uint64_t *v)
{
    *v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
        if (*p >= end) return -EINVAL;
        uint8_t b = *(*p)++;
        *v |= (uint64_t)(b & 0x7f) << shift;
        if (!(b & 0x80)) return 0;
    }
    return -EINVAL;
}

/* Mesh3d message: 3 = vertex_buffer float (fixed32, one record each), 4 = index_buffer varint. */
static int decode_mesh3d(const uint8_t *p, const uint8_t *end, struct bg_mesh *m, int *nf, int *ni)
{
    *nf = *ni = 0;
    while (p < end) {
        uint64_t key, v;
        if (pb_varint(&p, end, &key)) return -EINVAL;
        int field = (int)(key >> 3), wt = (int)(key & 7);
        if (wt == 0) {
            if (pb_varint(&p, end, &v)) return -EINVAL;
            if (field == 4) {
                if (*ni >= BG_MAX_TRI * 3 || v >= BG_NV) return -EOVERFLOW;
                m->tri_closed[*ni / 3][*ni % 3] = (int)v;
                (*ni)++;
            }
        } else if (wt == 5) {
            if (end - p < 4) return -EINVAL;
            float f;
            memcpy(&f, p, 4);          /* little-endian float32 on every host we build for */
            p += 4;
            if (field == 3) {
                if (*nf >= BG_NV * 5) return -EOVERFLOW;
                int vi = *nf / 5, c = *nf % 5;   /* VERTEX_PT: x, y, z, u, v */
                if (c < 3) m->v[vi][c] = f * 10.0;   /* cm -> mm */
                else m->uv[vi][c - 3] = f;
                (*nf)++;
            }
        } else if (wt == 2) {
            if (pb_varint(&p, end, &v) || (uint64_t)(end - p) < v) return -EINVAL;
            p += v;
        } else if (wt == 1) {
            if (end - p < 8) return -EINVAL;
            p += 8;
        } else {
            return -EINVAL;
        }
    }
    return 0;
}

static int load_canonical(const char *dir, struct bg_mesh *m)
{
    size_t jl, dl;
    char *js = slurp(dir, MP_DIR "face_mesh_solution_packed_assets_loader.js", &jl);
    if (!js) return -ENOENT;
    long s, e;
    int rc = manifest_range(js, GEOM_NAME, &s, &e);
    free(js);
    if (rc) {
        LOG_E("basisgen", "%s/" MP_DIR "face_mesh_solution_packed_assets_loader.js: no byte range for " GEOM_NAME, dir);
        return -EINVAL;
    }
    char *data = slurp(dir, MP_DIR "face_mesh_solution_packed_assets.data", &dl);
    if (!data) return -ENOENT;
    if ((size_t)e > dl) {
        LOG_E("basisgen", "packed assets: range %ld..%ld beyond the %zu-byte file", s, e, dl);
        free(data);
        return -EINVAL;
    }
    /* Top level: field 1 = Mesh3d (length-delimited), field 2 = Procrustes landmark basis (skipped). */
    const uint8_t *p = (const uint8_t *)data + s, *end = (const uint8_t *)data + e;
    int nf = -1, ni = -1;
    rc = -EINVAL;
    while (p < end) {
        uint64_t key, len;
        if (pb_varint(&p, end, &key) || (key & 7) != 2 || pb_varint(&p, end, &len) || (uint64_t)(end - p) < len) break;
        if ((key >> 3) == 1) rc = decode_mesh3d(p, p + len, m, &nf, &ni);
        p += len;
    }
    free(data);
    if (rc || nf != BG_NV * 5 || ni % 3) {
        LOG_E("basisgen", GEOM_NAME ": decoded %d floats and %d indices, expected %d floats (468 x VERTEX_PT) and a multiple of 3",
              nf, ni, BG_NV * 5);
        return -EINVAL;
    }
    m->nv = BG_NV;
    m->ntri_closed = ni / 3;
    return 0;
}

/* FACEMESH_TESSELATION: [[a,b],[b,c],[c,a],...]. */
static int load_tesselation(const char *dir, struct bg_mesh *m)
{
    size_t len;
    char *js = slurp(dir, MP_DIR "face_mesh.js", &len);
    if (!js) return -ENOENT;
    const char *p = strstr(js, "\"FACEMESH_TESSELATION\",[");
    int n = 0, rc = 0, pairs[3][2];
    if (!p) {
        LOG_E("basisgen", "%s/" MP_DIR "face_mesh.js: no FACEMESH_TESSELATION export", dir);
        free(js);
        return -EINVAL;
    }
    p += strlen("\"FACEMESH_TESSELATION\",[");
    for (;;) {
        int a, b, used;
        if (sscanf(p, " [%d ,%d ]%n", &a, &b, &used) != 2) break;
        p += used;
        if (a < 0 || a >= BG_NV || b < 0 || b >= BG_NV) { rc = -EINVAL; break; }
        pairs[n % 3][0] = a;
        pairs[n % 3][1] = b;
        if (n % 3 == 2) {
            /* a closed loop a->b, b->c, c->a */
            if (pairs[0][1] != pairs[1][0] || pairs[1][1] != pairs[2][0] || pairs[2][1] != pairs[0][0]) { rc = -EINVAL; break; }
            if (m->ntri >= BG_MAX_TRI) { rc = -EOVERFLOW; break; }
            int *t = m->tri[m->ntri++];
            t[0] = pairs[0][0]; t[1] = pairs[1][0]; t[2] = pairs[2][0];
        }
        n++;
        while (*p == ' ' || *p == '\n' || *p == '\r') p++;   /* the minified file wraps lines */
        if (*p == ',') p++;
        else break;
    }
    free(js);
    if (rc || n % 3 || m->ntri < 100) {
        LOG_E("basisgen", "face_mesh.js: FACEMESH_TESSELATION pair %d is not part of a closed triangle loop (%d triangles read)", n, m->ntri);
        return rc ? rc : -EINVAL;
    }
    return 0;
}

/* export const VTX68: number[] = [ comments and 68 numbers ]; */
static int load_vtx68(const char *dir, struct bg_mesh *m)
{
    size_t len;
    char *ts = slurp(dir, HUMAN_COORDS, &len);
    if (!ts) return -ENOENT;
    const char *p = strstr(ts, "export const VTX68");
    const char *q = p ? strchr(p, '[') : NULL;
    int n = 0;
    if (q) q = strchr(q + 1, '[');   /* skip the "number[]" type */
    if (q) q++;
    while (q && *q && *q != ']') {
        if (q[0] == '/' && q[1] == '*') {
            const char *c = strstr(q + 2, "*/");
            q = c ? c + 2 : NULL;
        } else if (*q >= '0' && *q <= '9') {
            long v = strtol(q, (char **)&q, 10);
            if (n >= BG_NLM || v >= BG_NV) { n = -1; break; }
            m->lm[n++] = (int)v;
        } else {
            q++;
        }
    }
    free(ts);
    if (n != BG_NLM) {
        LOG_E("basisgen", "%s/" HUMAN_COORDS ": VTX68 has %d valid entries, expected 68", dir, n);
        return -EINVAL;
    }
    return 0;
}

int bg_lm_mirror(int k)
{
    static const int8_t pair[][2] = {   /* iBUG 68 mirror pairs (right side, left side) */
        {0, 16}, {1, 15}, {2, 14}, {3, 13}, {4, 12}, {5, 11}, {6, 10}, {7, 9},
        {17, 26}, {18, 25}, {19, 24}, {20, 23}, {21, 22}, {31, 35}, {32, 34},
        {36, 45}, {37, 44}, {38, 43}, {39, 42}, {40, 47}, {41, 46},
        {48, 54}, {49, 53}, {50, 52}, {55, 59}, {56, 58}, {60, 64}, {61, 63}, {65, 67},
    };
    for (size_t i = 0; i < AVB_COUNTOF(pair); i++) {
        if (pair[i][0] == k) return pair[i][1];
        if (pair[i][1] == k) return pair[i][0];
    }
    return k;
}

int bg_mesh_load_npm(const char *npm_dir, struct bg_mesh *m)
{
    memset(m, 0, sizeof *m);
    int rc = load_canonical(npm_dir, m);
    if (!rc) rc = load_tesselation(npm_dir, m);
    if (!rc) rc = load_vtx68(npm_dir, m);
    if (rc) return rc;
    /* The tesselation is consistently oriented (every inner edge is used once each way); make it
     * counter-clockwise seen from +z as a whole. A few triangles inside the lips face away from
     * +z, so triangles are never flipped one by one. */
    double area_z = 0;
    for (int t = 0; t < m->ntri; t++) {
        const int *f = m->tri[t];
        const double *a = m->v[f[0]], *b = m->v[f[1]], *c = m->v[f[2]];
        area_z += (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    }
    if (area_z < 0)
        for (int t = 0; t < m->ntri; t++) { int tmp = m->tri[t][1]; m->tri[t][1] = m->tri[t][2]; m->tri[t][2] = tmp; }
    /* Mirror map: the canonical vertices are exactly x-symmetric (checked: max error 0). */
    for (int i = 0; i < m->nv; i++) {
        int best = -1;
        double bd = 1e30;
        for (int j = 0; j < m->nv; j++) {
            double dx = m->v[j][0] + m->v[i][0], dy = m->v[j][1] - m->v[i][1], dz = m->v[j][2] - m->v[i][2];
            double d = dx * dx + dy * dy + dz * dz;
            if (d < bd) { bd = d; best = j; }
        }
        if (bd > 1e-6) {
            LOG_E("basisgen", "vertex %d has no mirror partner (nearest %.4f mm away)", i, sqrt(bd));
            return -EINVAL;
        }
        m->mirror[i] = best;
    }
    for (int k = 0; k < BG_NLM; k++)
        if (m->mirror[m->lm[k]] != m->lm[bg_lm_mirror(k)]) {
            LOG_E("basisgen", "VTX68: landmark %d (vertex %d) and its mirror %d (vertex %d) are not mirror vertices",
                  k, m->lm[k], bg_lm_mirror(k), m->lm[bg_lm_mirror(k)]);
            return -EINVAL;
        }
    return 0;
}

int bg_mesh_write_obj(const struct bg_mesh *m, const char *path)
{
    FILE *f = fopen(path, "w");
    if (!f) {
        LOG_E("basisgen", "%s: %s", path, strerror(errno));
        return -errno;
    }
    fprintf(f, "# MediaPipe canonical face (Apache-2.0), decoded by avatarbox from npm @mediapipe/face_mesh@0.4.1657299874\n"
               "# vertices: " GEOM_NAME ", scaled cm -> mm; faces: FACEMESH_TESSELATION (eyes and mouth open)\n");
    for (int i = 0; i < m->nv; i++)
        fprintf(f, "v %.6f %.6f %.6f\n", m->v[i][0], m->v[i][1], m->v[i][2]);
    for (int i = 0; i < m->nv; i++)
        fprintf(f, "vt %.6f %.6f\n", m->uv[i][0], m->uv[i][1]);
    for (int t = 0; t < m->ntri; t++)
        fprintf(f, "f %d/%d %d/%d %d/%d\n", m->tri[t][0] + 1, m->tri[t][0] + 1, m->tri[t][1] + 1, m->tri[t][1] + 1,
                m->tri[t][2] + 1, m->tri[t][2] + 1);
    return fclose(f) ? -EIO : 0;
}

int bg_mesh_write_lm(const struct bg_mesh *m, const char *path)
{
    FILE *f = fopen(path, "w");
    if (!f) {
        LOG_E("basisgen", "%s: %s", path, strerror(errno));
        return -errno;
    }
    fprintf(f, "# iBUG 68-point index -> mesh vertex, decoded from npm @vladmandic/human@3.3.6 (MIT) VTX68\n");
    for (int k = 0; k < BG_NLM; k++)
        fprintf(f, "%d %d\n", k, m->lm[k]);
    return fclose(f) ? -EIO : 0;
}
