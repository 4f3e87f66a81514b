/* SPDX-License-Identifier: Apache-2.0 */
/* blend_basis.c — parse and load the basis blob (format in blend_basis.h). */
#include "blend/blend_basis.h"
#include <errno.h>
#include <string.h>
#include "core/bytes.h"
#include "core/arena_file.h"
#include "core/log.h"

size_t blend_blob_size(int nv, int nt, int ntri, int nlm)
{
    size_t s = BLEND_HEADER_SIZE;
    s += (size_t)nt * (BLEND_NAME_LEN + sizeof(struct blend_target_meta));
    s += (size_t)nv * 3 * sizeof(int32_t);
    s += (size_t)ntri * 3 * sizeof(uint16_t);
    s += (size_t)nlm * sizeof(uint16_t);
    s = (s + 1) & ~(size_t)1;   /* int16 alignment (always true with these sizes, kept explicit) */
    s += (size_t)nt * (size_t)nv * 3 * sizeof(int16_t);
    return s;
}


int blend_basis_parse(const void *blob, size_t len, const char *what, struct blend_basis *b)
{
    const uint8_t *p = blob;
    memset(b, 0, sizeof *b);
    if (len < BLEND_HEADER_SIZE) {
        LOG_E("blend", "%s: %zu bytes, shorter than the %d-byte header", what, len, BLEND_HEADER_SIZE);
        return -EINVAL;
    }
    if ((uintptr_t)blob & 3u) {
        LOG_E("blend", "%s: blob is not 4-byte aligned", what);
        return -EINVAL;
    }
    if (avb_le32(p) != BLEND_MAGIC) {
        LOG_E("blend", "%s: magic 0x%08x is not \"AVBS\" (not a basis file)", what, avb_le32(p));
        return -EINVAL;
    }
    if (avb_le16(p + 4) != BLEND_VERSION) {
        LOG_E("blend", "%s: version %u, this build reads version %d", what, avb_le16(p + 4), BLEND_VERSION);
        return -EINVAL;
    }
    if (avb_le16(p + 6) != BLEND_HEADER_SIZE) {
        LOG_E("blend", "%s: header_size %u != %d", what, avb_le16(p + 6), BLEND_HEADER_SIZE);
        return -EINVAL;
    }
    int nv = avb_le16(p + 8), nt = avb_le16(p + 10), ntri = avb_le16(p + 12), nlm = avb_le16(p + 24);
    if (nv < 3 || nv > BLEND_MAX_VERTICES || nt < 1 || nt > BLEND_MAX_TARGETS || ntri < 1) {
        LOG_E("blend", "%s: counts n_vertices %d (3..%d), n_targets %d (1..%d), n_triangles %d (>= 1) out of range",
              what, nv, BLEND_MAX_VERTICES, nt, BLEND_MAX_TARGETS, ntri);
        return -EOVERFLOW;
    }
    if (nlm > BLEND_MAX_LANDMARKS) {
        LOG_E("blend", "%s: n_landmarks %d > %d", what, nlm, BLEND_MAX_LANDMARKS);
        return -EOVERFLOW;
    }
    if (p[14] != BLEND_DELTA_FRAC_BITS || p[15] != BLEND_UNIT_MM) {
        LOG_E("blend", "%s: delta_frac_bits %u / unit %u, expected %d (mm_q10) / %d (mm)", what, p[14], p[15],
              BLEND_DELTA_FRAC_BITS, BLEND_UNIT_MM);
        return -EINVAL;
    }
    size_t want = blend_blob_size(nv, nt, ntri, nlm);
    uint32_t payload = avb_le32(p + 16);
    if (payload != want - BLEND_HEADER_SIZE || len != want) {
        LOG_E("blend", "%s: payload_size %u and file size %zu, the counts (%d vertices, %d targets, %d triangles) need %zu",
              what, payload, len, nv, nt, ntri, want);
        return -EINVAL;
    }
    for (int i = 26; i < 32; i++)
        if (p[i]) {
            LOG_E("blend", "%s: reserved header byte %d is not zero", what, i);
            return -EINVAL;
        }
    uint32_t crc = avb_crc32(0, p + BLEND_HEADER_SIZE, payload);
    if (crc != avb_le32(p + 20)) {
        LOG_E("blend", "%s: CRC 0x%08x of the payload != 0x%08x in the header (file damaged)", what, crc, avb_le32(p + 20));
        return -EINVAL;
    }
    const uint8_t *q = p + BLEND_HEADER_SIZE;
    b->names = (const char (*)[BLEND_NAME_LEN])q;
    q += (size_t)nt * BLEND_NAME_LEN;
    b->meta = (const struct blend_target_meta *)q;
    q += (size_t)nt * sizeof(struct blend_target_meta);
    b->neutral_mm_q10 = (const int32_t *)(const void *)q;
    q += (size_t)nv * 3 * sizeof(int32_t);
    b->triangles = (const uint16_t *)(const void *)q;
    q += (size_t)ntri * 3 * sizeof(uint16_t);
    b->landmarks = (const uint16_t *)(const void *)q;
    q += (size_t)nlm * sizeof(uint16_t);
    q = p + (((size_t)(q - p) + 1) & ~(size_t)1);
    b->dv_mm_q10 = (const int16_t *)(const void *)q;
    for (int t = 0; t < nt; t++) {
        const char *nm = b->names[t];
        size_t l = strnlen(nm, BLEND_NAME_LEN);
        if (l == 0 || l == BLEND_NAME_LEN) {
            LOG_E("blend", "%s: target %d: name is empty or not NUL-terminated", what, t);
            return -EINVAL;
        }
        for (size_t k = 0; k < l; k++)
            if (nm[k] <= ' ' || nm[k] > '~') {
                LOG_E("blend", "%s: target %d: name has a non-printable byte 0x%02x", what, t, (unsigned char)nm[k]);
                return -EINVAL;
            }
        for (int u = 0; u < t; u++)
            if (!strcmp(b->names[u], nm)) {
                LOG_E("blend", "%s: targets %d and %d are both named '%s'", what, u, t, nm);
                return -EINVAL;
            }
        if (b->meta[t].set > BLEND_SET_ARKIT || b->meta[t].side > BLEND_SIDE_RIGHT) {
            LOG_E("blend", "%s: target %d '%s': set %u / side %u out of range", what, t, nm, b->meta[t].set, b->meta[t].side);
            return -EINVAL;
        }
    }
    for (int i = 0; i < ntri * 3; i++)
        if (b->triangles[i] >= nv) {
            LOG_E("blend", "%s: triangle %d: vertex index %u >= n_vertices %d", what, i / 3, b->triangles[i], nv);
            return -EINVAL;
        }
    for (int i = 0; i < nlm; i++)
        if (b->landmarks[i] >= nv) {
            LOG_E("blend", "%s: landmark %d: vertex index %u >= n_vertices %d", what, i, b->landmarks[i], nv);
            return -EINVAL;
        }
    b->n_landmarks = nlm;
    b->n_vertices = nv;
    b->n_targets = nt;
    b->n_triangles = ntri;
    return 0;
}

int blend_basis_load(struct avb_arena *a, const char *path, struct blend_basis *b)
{
    struct avb_file_bytes f;
    int rc = avb_arena_read_file(a, path, 1 << 24, 8, "blend", "made by `avatarbox basis`, see docs/blendshapes.md", &f);
    return rc ? rc : blend_basis_parse(f.p, f.len, path, b);
}

int blend_basis_find(const struct blend_basis *b, const char *name)
{
    for (int t = 0; t < b->n_targets; t++)
        if (!strcmp(b->names[t], name)) return t;
    return -ENOENT;
}

int blend_basis_find_au(const struct blend_basis *b, int au)
{
    for (int t = 0; t < b->n_targets; t++)
        if (b->meta[t].set == BLEND_SET_AU && b->meta[t].au == au) return t;
    return -ENOENT;
}
