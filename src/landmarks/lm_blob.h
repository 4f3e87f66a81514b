/* SPDX-License-Identifier: Apache-2.0 */
/* lm_blob.h — the on-disk layout of the converted landmark model (build/models/lm68*.bin), shared by
 * the converter (src/host/tools/lm_convert.c), the loader (lm_model.c) and the tests. Internal to the
 * landmarks stage; the public contract is landmarks.h.
 *
 * Little-endian, one 128-byte header then sections at 64-byte aligned offsets (cache lines):
 *   MEAN_Q24    int32 [2P]             mean shape, box units Q24 (0.5 box = 8388608), |mean| < 2
 *   ANCHOR      uint8 [C][K]           feature-pool anchor landmark (< P)
 *   DELTA_Q24   int32 [C][K][2]        pool offset from its anchor, box units Q24 (0.1 = 1677722)
 *   ACC_SHIFT   uint8 [C]              q_c: Q of cascade c's int32 leaf accumulator
 *   TREE        uint32 [C][T][L]       one tree per 4L bytes (64 = one cache line at depth 4): word i
 *                                      (i < N) is node i in heap order (children 2i+1 left, 2i+2
 *                                      right) plus leaf i's shift; word N carries leaf N's shift only
 *   LEAF_Q      int16 [C][T][L][2P]    shape increments, Q(s_l) box units, learning rate folded in
 *   MEAN_F, DELTA_F, LEAF_F            float copies (flag LM_BLOB_FLOAT only: the reference blob)
 * with P points, C cascades, T trees per cascade, K pool features, depth D, N = 2^D - 1, L = 2^D.
 * A TREE word (lm_tree_word() packs it, LM_NODE_* unpack it):
 *   bits  0.. 8  i1, bits 9..17 i2     pool indices (K <= 512)
 *   bits 18..27  thr                   two's complement, -512..511 (the writer stores -256..256)
 *   bits 28..31  d_l = q_c - s_l       leaf l's shift below the accumulator's Q (0..15)
 * A node goes left iff f[i1] - f[i2] > thr, thr = floor(dlib's float threshold): for integer
 * intensities exactly dlib's float test. Leaf l of the tree adds leaf_q * 2^d_l to the Q(q_c)
 * accumulator. Example: i1 = 300, i2 = 17, thr = -20, leaf shift s_l = 22 under q_c = 25 (d = 3):
 *   300 | 17 << 9 | (-20 & 1023) << 18 | 3 << 28 = 0x3FB1_212C; the walk reads 300, 17, -20, and the
 *   sum adds the leaf's int16 values times 8. One line per tree holds every node the walk visits and
 *   the shift of the leaf it ends in (the leaf row itself is 2P int16, 272 bytes at P = 68).
 * CRC32 (IEEE 802.3, zlib's crc32) covers bytes [24, file_bytes): the rest of the header and all
 * sections. Example: the 68-point, 15 x 500, depth-4, pool-500 dlib model gives file_bytes
 * 33 188 352 (compact; 32.6 MB of it int16 leaves, 0.48 MB trees) and 98 528 960 with the float
 * section. Version 1 stored 6-byte nodes {u16 i1, u16 i2, i16 thr} and the leaf shifts apart
 * (LEAF_SHIFT uint8 [C][T][L]): a walk touched 2-3 lines of nodes and one more for the shift. */
#ifndef AVB_LM_BLOB_H
#define AVB_LM_BLOB_H
#include <stdint.h>
#include <stddef.h>
#include "core/crc32.h"  /* avb_crc32: the checksum of this format */

#define LM_BLOB_MAGIC      "AVBLM68\n"
#define LM_BLOB_VERSION    2u
#define LM_BLOB_HEADER     128u
#define LM_BLOB_ALIGN      64u
#define LM_BLOB_CRC_FROM   24u         /* first byte covered by the CRC (after the crc field) */
#define LM_BLOB_FLOAT      1u          /* flags: float reference section present */

#define LM_MAX_CASCADES    64          /* stack/overflow bounds checked at load */
#define LM_MAX_TREES       4096        /* leaf indices per cascade live on the stack (uint8) */
#define LM_MAX_POOL        512         /* 9-bit indices in a TREE word; feature values on the stack */
#define LM_MAX_DEPTH       8           /* 256 leaves: leaf index fits uint8 */
#define LM_SHAPE_Q         24          /* fixed-path shape: box units Q24 in int32, saturated at +-32 */

enum lm_section {
    LM_SEC_MEAN_Q24, LM_SEC_ANCHOR, LM_SEC_DELTA_Q24, LM_SEC_ACC_SHIFT, LM_SEC_TREE, LM_SEC_LEAF_Q,
    LM_SEC_MEAN_F, LM_SEC_DELTA_F, LM_SEC_LEAF_F, LM_SEC_COUNT
};

/* TREE word fields (layout above) */
#define LM_NODE_I1(w)      ((int)((w) & 511u))
#define LM_NODE_I2(w)      ((int)(((w) >> 9) & 511u))
#define LM_NODE_THR(w)     ((int32_t)((uint32_t)(w) << 4) >> 22)  /* arithmetic shift: sign of bit 27 */
#define LM_LEAF_D(w)       ((int)((w) >> 28))
#define LM_THR_MIN         (-512)
#define LM_THR_MAX         511
static inline uint32_t lm_tree_word(unsigned i1, unsigned i2, int thr, unsigned d)
{
    return (i1 & 511u) | (i2 & 511u) << 9 | ((uint32_t)thr & 1023u) << 18 | (d & 15u) << 28;
}

struct lm_blob_header {
    char magic[8];
    uint32_t version;
    uint32_t header_bytes;
    uint32_t file_bytes;
    uint32_t crc32;
    uint16_t points, cascades, trees, depth, pool, flags;
    uint32_t reserved;
    uint32_t offset[LM_SEC_COUNT];
    uint8_t pad[LM_BLOB_HEADER - 40 - 4 * LM_SEC_COUNT];
};
_Static_assert(sizeof(struct lm_blob_header) == LM_BLOB_HEADER, "blob header is 128 bytes");

/* Size in bytes of section s for the given counts (0 for float sections when flags lack the bit). */
size_t lm_blob_section_bytes(const struct lm_blob_header *h, int s);


/* Float model as parsed from dlib (the converter fills it; tests build small synthetic ones). */
struct lm_blob_src {
    int points, cascades, trees, depth, pool;
    const float *mean;            /* [2P] x0,y0,x1,y1,... box units */
    const uint32_t *anchor;       /* [C][K] */
    const float *delta;           /* [C][K][2] */
    const uint32_t *split_idx;    /* [C][T][N][2] */
    const float *split_thr;       /* [C][T][N] */
    const float *leaf;            /* [C][T][L][2P] */
};
/* Quantises src and writes the blob (with_float: also the float reference section) to path.
 * progress: NULL or a progress display (core/progress.h: a bar on a terminal, nothing in a log). Returns 0 or -errno (logged with the field). */
struct avb_progress;
int lm_blob_write(const char *path, const struct lm_blob_src *src, int with_float, struct avb_progress *progress);
#endif
