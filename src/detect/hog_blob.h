/* SPDX-License-Identifier: Apache-2.0 */
/* hog_blob.h — the HOG face-detector blob (build/models/face_hog.bin), shared by the build-time
 * converter (src/tools/hog_convert.cpp, which links dlib) and the loader (hog_model.c).
 *
 * Content: what dlib's get_frontal_face_detector() holds — an object_detector over
 * scan_fhog_pyramid<pyramid_down<6>>: n_filters linear filters over 31 fHOG planes, each with its
 * threshold; the scanner geometry (80x80 window, 8 px cells, padding 0 -> 10x10 cell filters,
 * layers down to 64x64 px, at most 1000 levels); the overlap test of the non-maximum suppression.
 * The float filters are stored as dlib applies them: the rank-1 (separable) terms that
 * scan_fhog_pyramid::build_fhog_filterbank derives by SVD (col filter x row filter, per plane);
 * the fixed-point path uses the sum of those terms as one int16 filter per detector.
 *
 * Layout, little-endian; 32-bit words read with memcpy (never cast):
 *   header (HOG_BLOB_HDR_BYTES = 80): 20 u32, indices HOG_H_* below; crc32 (IEEE) covers header
 *     bytes 0..75 then the payload.
 *   payload, in this order:
 *     nms      f64 iou_thresh, f64 covered_thresh                     (dlib test_box_overlap)
 *     filters  n_filters x { f64 thresh, u32 n_terms, u32 zero }      (score >= thresh: a hit)
 *     terms    per filter, its n_terms in ascending plane order:
 *              { u32 plane, f32 col[filt_rows], f32 row[filt_cols] }  (value(y,x) = col[y] * row[x])
 *     fixed    n_filters x filt_rows x filt_cols x 32 x i16 w_q   (plane 31 is zero padding)
 * Q format of the fixed filters: w_q = round(w * 2^w_frac), w_frac in the header (chosen by the
 * converter so that max |w| fits int16 and the worst-case window score fits int32 with Q14
 * features; frontal_face_detector: 5 filters, 305 terms, w_frac 10, max |w| 0.3739 -> 383, largest
 * L1 116.6 -> worst-case score 116.6 * 0.75 * 2^24 < 2^31). */
#ifndef AVB_HOG_BLOB_H
#define AVB_HOG_BLOB_H
#include <stdint.h>
#include <string.h>
#include "core/crc32.h"

#define HOG_BLOB_MAGIC 0x47485641u /* "AVHG" read as a little-endian u32 */
#define HOG_BLOB_VERSION 1u
#define HOG_BLOB_HDR_BYTES 80u
#define HOG_PLANES 31              /* fHOG features per cell */
#define HOG_PLANES_PAD 32          /* fixed-point cell stride (plane 31 = 0) */
#define HOG_MAX_FILTERS 16
#define HOG_MAX_FILT 32            /* filter rows / cols */
#define HOG_FEAT_FRAC 14           /* fixed-point features: Q14 (0.1 -> 1638) */

enum {
    HOG_H_MAGIC, HOG_H_VERSION, HOG_H_HDR_BYTES, HOG_H_FILTERS, HOG_H_PLANES, HOG_H_FILT_ROWS,
    HOG_H_FILT_COLS, HOG_H_CELL, HOG_H_PADDING, HOG_H_WIN_W, HOG_H_WIN_H, HOG_H_PYR_N,
    HOG_H_MIN_LAYER_W, HOG_H_MIN_LAYER_H, HOG_H_MAX_LEVELS, HOG_H_TERMS, HOG_H_W_FRAC,
    HOG_H_RESERVED, HOG_H_PAYLOAD, HOG_H_CRC, HOG_H_WORDS
};

static inline uint32_t hog_rd32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static inline void hog_wr32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); p[2] = (uint8_t)(v >> 16); p[3] = (uint8_t)(v >> 24);
}
static inline float hog_rdf32(const uint8_t *p) { uint32_t u = hog_rd32(p); float f; memcpy(&f, &u, 4); return f; }
static inline double hog_rdf64(const uint8_t *p)
{
    uint64_t u = (uint64_t)hog_rd32(p) | (uint64_t)hog_rd32(p + 4) << 32;
    double d;
    memcpy(&d, &u, 8);
    return d;
}
#endif
