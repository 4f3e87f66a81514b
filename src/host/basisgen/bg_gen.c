/* SPDX-License-Identifier: Apache-2.0 */
/* bg_gen.c — solve all targets and pack the basis blob (see bg_gen.h). Host tool. */
#include "basisgen/bg_gen.h"
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "basisgen/bg_lap.h"
#include "blend/blend_basis.h"
#include "core/bytes.h"
#include "core/log.h"

int bg_generate(const struct bg_mesh *m, struct bg_result *r)
{
    struct bg_lap L;
    int rc = bg_lap_init(&L, m);
    if (rc) return rc;
    r->nt = bg_targets_build(m, r->t);
    for (int t = 0; t < r->nt && !rc; t++) {
        rc = bg_lap_solve(&L, m->lm, BG_NLM, (const double (*)[3])r->t[t].d, r->t[t].r_mm, r->u[t], r->delta[t]);
        if (rc) LOG_E("basisgen", "target %s: solve failed (%d)", r->t[t].name, rc);
    }
    bg_lap_free(&L);
    return rc;
}


int bg_blob_build(const struct bg_mesh *m, const struct bg_result *r, void **blob, size_t *len)
{
    const int nv = m->nv, nt = r->nt, ntri = m->ntri;
    size_t n = blend_blob_size(nv, nt, ntri, BG_NLM);
    uint8_t *p = calloc(1, n);
    if (!p) return -ENOMEM;
    uint8_t *q = p + BLEND_HEADER_SIZE;
    for (int t = 0; t < nt; t++, q += BLEND_NAME_LEN)
        memcpy(q, r->t[t].name, strnlen(r->t[t].name, BLEND_NAME_LEN - 1));
    for (int t = 0; t < nt; t++, q += 4) {
        q[0] = (uint8_t)r->t[t].set;
        q[1] = (uint8_t)r->t[t].side;
        q[2] = (uint8_t)r->t[t].au;
    }
    for (int i = 0; i < nv; i++)
        for (int k = 0; k < 3; k++, q += 4)
            avb_put_le32(q, (uint32_t)(int32_t)lrint(m->v[i][k] * 1024.0));
    for (int t = 0; t < ntri; t++)
        for (int k = 0; k < 3; k++, q += 2) avb_put_le16(q, (uint16_t)m->tri[t][k]);
    for (int k = 0; k < BG_NLM; k++, q += 2) avb_put_le16(q, (uint16_t)m->lm[k]);
    q = p + (((size_t)(q - p) + 1) & ~(size_t)1);
    for (int t = 0; t < nt; t++)
        for (int i = 0; i < nv; i++)
            for (int k = 0; k < 3; k++, q += 2) {
                long v = lrint(r->u[t][i][k] * 1024.0);
                if (v < INT16_MIN || v > INT16_MAX) {
                    LOG_E("basisgen", "target %s vertex %d: delta %.2f mm outside the mm_q10 int16 range (+/-32 mm)",
                          r->t[t].name, i, r->u[t][i][k]);
                    free(p);
                    return -ERANGE;
                }
                avb_put_le16(q, (uint16_t)(int16_t)v);
            }
    avb_put_le32(p, BLEND_MAGIC);
    avb_put_le16(p + 4, BLEND_VERSION);
    avb_put_le16(p + 6, BLEND_HEADER_SIZE);
    avb_put_le16(p + 8, (uint16_t)nv);
    avb_put_le16(p + 10, (uint16_t)nt);
    avb_put_le16(p + 12, (uint16_t)ntri);
    p[14] = BLEND_DELTA_FRAC_BITS;
    p[15] = BLEND_UNIT_MM;
    avb_put_le16(p + 24, BG_NLM);
    avb_put_le32(p + 16, (uint32_t)(n - BLEND_HEADER_SIZE));
    avb_put_le32(p + 20, avb_crc32(0, p + BLEND_HEADER_SIZE, n - BLEND_HEADER_SIZE));
    *blob = p;
    *len = n;
    return 0;
}

int bg_write_file(const char *path, const void *data, size_t len)
{
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        LOG_E("basisgen", "%s: %s", tmp, strerror(errno));
        return -errno;
    }
    int ok = fwrite(data, 1, len, f) == len;
    if (fclose(f) || !ok || rename(tmp, path)) {
        LOG_E("basisgen", "%s: write failed", path);
        remove(tmp);
        return -EIO;
    }
    return 0;
}
