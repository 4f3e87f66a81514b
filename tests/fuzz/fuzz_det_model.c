/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the face-cascade blob loader (src/detect/det_model.c). The header CRC (last
 * header word, over the first 60 header bytes and the payload) is recomputed for each input; a
 * loaded cascade then runs over a small image. */
#include <stdlib.h>
#include "fuzz_common.h"
#include "core/arena.h"
#include "core/crc32.h"
#include "detect/detect.h"
#include "detect/det_blob.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int init;
    static uint8_t img[120 * 100];
    if (!init) { fz_quiet(); for (size_t i = 0; i < sizeof img; i++) img[i] = (uint8_t)((i * 7) ^ (i >> 5)); init = 1; }
    if (size > (4u << 20)) return 0;
    uint8_t *b = malloc(size ? size : 1);
    memcpy(b, data, size);
    if (size >= DET_BLOB_HDR_BYTES) {
        uint32_t payload = fz_le32(b + 4 * DET_H_PAYLOAD);
        if (payload <= size - DET_BLOB_HDR_BYTES) {
            uint32_t crc = avb_crc32(0, b, DET_BLOB_HDR_BYTES - 4);
            fz_put_le32(b + 4 * DET_H_CRC, avb_crc32(crc, b + DET_BLOB_HDR_BYTES, payload));
        }
    }
    static void *mem;
    static size_t have;
    size_t bytes = 3 * size + (2u << 20);
    if (bytes > have) { free(mem); mem = malloc(bytes); have = bytes; } /* kept: ASan makes big mallocs slow */
    struct avb_arena a;
    avb_arena_init(&a, "fuzz", mem, bytes);
    struct det_model *m;
    if (det_model_load(b, size, "fuzz", &a, &m) == 0) {
        struct det *d;
        if (det_init(m, &a, 120, 100, &d) == 0) {
            struct det_params p;
            det_params_default(&p, m);
            struct det_box boxes[16];
            det_detect(d, &(struct avb_grey){ img, 120, 100, 120 }, NULL, &p, boxes, 16, NULL);
        }
    }
    free(b);
    return 0;
}
