/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the landmark model loader (src/landmarks/lm_model.c). The CRC32 at offset 20
 * (covering bytes 24..end) is recomputed for each input so mutations reach the layout checks; a
 * loaded model is then fitted once on a small image (index ranges proven by the loader). */
#include <stdlib.h>
#include "fuzz_common.h"
#include "core/arena.h"
#include "core/crc32.h"
#include "landmarks/landmarks.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int init;
    static uint8_t img[96 * 96];
    if (!init) { fz_quiet(); for (size_t i = 0; i < sizeof img; i++) img[i] = (uint8_t)(i * 37); init = 1; }
    if (size > (8u << 20)) return 0;
    uint8_t *b = malloc(size ? size : 1);
    memcpy(b, data, size);
    if (size >= 24) fz_put_le32(b + 20, avb_crc32(0, b + 24, size - 24));
    const char *path = fz_as_file(b, size);
    free(b);
    if (!path) return 0;
    size_t need = 0;
    if (lm_model_arena_bytes(path, &need) || need > (64u << 20)) return 0;
    void *mem = malloc(need + 4096);
    struct avb_arena a;
    avb_arena_init(&a, "fuzz", mem, need + 4096);
    struct lm_model *m;
    if (lm_model_load(path, &a, &m) == 0) {
        struct lm_box box = { 10, 10, 80, 80 };
        struct lm_shape s;
        lm_fit_fixed(m, &(struct avb_grey){ img, 96, 96, 96 }, &box, &s);
        if (lm_model_has_float(m)) lm_fit_float(m, &(struct avb_grey){ img, 96, 96, 96 }, &box, &s);
    }
    free(mem);
    return 0;
}
