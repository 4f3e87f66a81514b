/* SPDX-License-Identifier: Apache-2.0 */
/* det_blob.h — the fixed-point face-cascade blob (build/models/face_cascade.bin), shared by the
 * build-time converter (src/host/tools/cascade_convert.c) and the loader (det_model.c).
 *
 * Layout, all little-endian 32-bit words (4-byte aligned, read with memcpy, never cast):
 *   header (DET_BLOB_HDR_BYTES = 64):
 *     magic "AVFC", version 1, header_bytes 64, win_w, win_h, n_stages, n_trees, n_nodes,
 *     n_leaves, n_features, flags (bit 0: tilted features, refused by the loader; bit 1: LBP),
 *     leaf_frac 22, node_frac 28, payload_bytes, cat_words (0 for Haar, 8 for LBP: 256-bit
 *     category subsets), crc32 (IEEE, over header bytes 0..59 then payload).
 *   payload, in this order:
 *     stages   n_stages   x { i32 thr_q22, u32 n_trees }           trees of a stage are consecutive
 *     trees    n_trees    x { u32 n_nodes }                         nodes of a tree are consecutive
 *     nodes    n_nodes    x { i32 left, i32 right, u32 feature, i32 thr_q28 }
 *                         left/right > 0: node index inside the tree (always > the parent's);
 *                         <= 0: leaf -left of the tree (a tree of n nodes has n+1 leaves)
 *     leaves   n_leaves   x { i32 leaf_q22 }
 *     features n_features x { u32 n_rects (2..3), u32 tilted, 3 x { u8 x, y, w, h, i32 weight } }
 *              (LBP: n_rects 1, the cell of a 3x3 grid of cells, weight 0)
 *     subsets  n_nodes x cat_words x u32   (LBP only: node goes left when bit code of the
 *              feature's 8-bit LBP code is set, OpenCV's categorical split)
 * Q formats (Haar and LBP alike): thr_q22 / leaf_q22 = value * 2^22 (OpenCV stage threshold 0.822689 -> 3450648; the
 * stage threshold already has OpenCV's THRESHOLD_EPS 1e-5 subtracted); thr_q28 = node threshold
 * * 2^28 (0.0043272 -> 1161572), compared against feature/(area * stddev); weights are integers
 * (OpenCV's Haar weights -1, 2, 3), the converter refuses any other. */
#ifndef AVB_DET_BLOB_H
#define AVB_DET_BLOB_H
#include <stddef.h>
#include <stdint.h>
#include "core/crc32.h"  /* avb_crc32: the checksum of this format */

#define DET_BLOB_MAGIC 0x43465641u /* "AVFC" read as a little-endian u32 */
#define DET_BLOB_VERSION 1u
#define DET_BLOB_HDR_BYTES 64u
#define DET_BLOB_LEAF_FRAC 22 /* leaf and stage-threshold fraction bits: |stage sum| < 512 */
#define DET_BLOB_NODE_FRAC 28 /* node-threshold fraction bits: |threshold| < 8 */
#define DET_BLOB_STAGE_BYTES 8u
#define DET_BLOB_TREE_BYTES 4u
#define DET_BLOB_NODE_BYTES 16u
#define DET_BLOB_LEAF_BYTES 4u
#define DET_BLOB_FEAT_BYTES 32u
#define DET_BLOB_FLAG_TILTED 1u
#define DET_BLOB_FLAG_LBP 2u
#define DET_BLOB_LBP_WORDS 8u /* 256 categories / 32 bits */
/* Index of each header word. */
enum {
    DET_H_MAGIC, DET_H_VERSION, DET_H_HDR_BYTES, DET_H_WIN_W, DET_H_WIN_H, DET_H_STAGES, DET_H_TREES,
    DET_H_NODES, DET_H_LEAVES, DET_H_FEATURES, DET_H_FLAGS, DET_H_LEAF_FRAC, DET_H_NODE_FRAC,
    DET_H_PAYLOAD, DET_H_CAT_WORDS, DET_H_CRC, DET_H_WORDS
};

static inline uint32_t det_rd32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static inline void det_wr32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); p[2] = (uint8_t)(v >> 16); p[3] = (uint8_t)(v >> 24);
}
#endif
