/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the blendshape basis parser (src/blend/blend_basis.c). The payload CRC at
 * offset 20 is recomputed for each input so mutations reach the count and index checks; a parsed
 * basis is evaluated once (every index it holds must stay inside it). */
#include <stdlib.h>
#include "fuzz_common.h"
#include "blend/blend_basis.h"
#include "core/crc32.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int init;
    if (!init) { fz_quiet(); init = 1; }
    if (size > (8u << 20)) return 0;
    uint32_t *al = malloc((size / 4 + 1) * 4); /* 4-byte aligned, as the parser requires */
    uint8_t *b = (uint8_t *)al;
    memcpy(b, data, size);
    if (size >= BLEND_HEADER_SIZE) {
        uint32_t payload = fz_le32(b + 16);
        if (payload <= size - BLEND_HEADER_SIZE) fz_put_le32(b + 20, avb_crc32(0, b + BLEND_HEADER_SIZE, payload));
    }
    struct blend_basis bb;
    if (blend_basis_parse(b, size, "fuzz", &bb) == 0) {
        volatile int32_t s = 0;
        for (int t = 0; t < bb.n_targets; t++) s += bb.dv_mm_q10[(size_t)t * bb.n_vertices * 3];
        for (int i = 0; i < bb.n_triangles * 3; i++) if (bb.triangles[i] >= bb.n_vertices) abort();
        for (int i = 0; i < bb.n_landmarks; i++) if (bb.landmarks[i] >= bb.n_vertices) abort();
        blend_basis_find(&bb, "jawOpen");
        (void)s;
    }
    free(al);
    return 0;
}
