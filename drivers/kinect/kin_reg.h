/* SPDX-License-Identifier: Apache-2.0 */
/* kin_reg.h — depth raw -> millimetres and depth -> RGB registration from the device calibration
 * (zero plane, const_shift, 29 registration params, pad info; docs/reference/kinect-v1-protocol.md#calibration-data), bit-identical in intent to
 * libfreenect's FREENECT_DEPTH_MM / FREENECT_DEPTH_REGISTERED on x86-64 / arm64.
 *
 * All tables are computed in integers: every IEEE single from the device is decoded exactly to Q40
 * (value * 2^40 in an int64; e.g. 7.5 cm -> 8246337208320), the formulas are rearranged into one
 * rational each and evaluated with 128-bit products and one truncating division, so the result is
 * the truncation of the exact value (libfreenect's doubles agree except within ~1e-12 of an
 * integer, never seen on real-looking parameters; tests compare with a double reference):
 *   mm(raw)   = 80 Z E / (8 E - k P),  k = 2 raw - 8 const_shift - 3   (= 10 (m Z/(E-m) + Z))
 *   shift(d)  = (2560 rc (d - 10 Z) + 96 Q d) / (Q d),  Q = float(float(2 P) * 10)  (pixel units)
 * with P ref pixel size, Z ref distance, E emitter distance, rc = 2.4f (libfreenect overrides the
 * device's rcmos distance). Out-of-int32 results take x86's "integer indefinite" 0x80000000 like
 * libfreenect's cvttpd2dq (so mm becomes 0 through the uint16 store). raw 2047 -> 0 mm.
 * Q formats: shift_q8 and x_q8 are 1/256 pixel (x_q8 = 384 means x = 1.5 px); the polynomial of
 * the 29 params runs in Q17 forward differences exactly as the firmware tables define them.
 * Registered output: for 0 < mm < 10000, nx = (x_q8 + shift_q8[mm]) / 256 (C truncation), ny = y,
 * skip nx >= 640, index = ny*640 + nx - 480*pad_start_lines (libfreenect's offset), nearest wins.
 * Known difference: an index outside the image is skipped here; libfreenect writes out of bounds.
 * Memory: kin_reg_init takes 640*480*10 bytes from the arena (x_q8, y, row_base); the rest lives in
 * struct kin_reg. */
#ifndef AVB_KIN_REG_H
#define AVB_KIN_REG_H
#include <stddef.h>
#include <stdint.h>
#include "core/arena.h"
#include "kinect/kinect.h"

#define KIN_DEPTH_W 640
#define KIN_DEPTH_H 480
#define KIN_MM_MAX 10000  /* FREENECT_DEPTH_MM_MAX_VALUE */
#define KIN_RAW_NONE 2047 /* FREENECT_DEPTH_RAW_NO_VALUE */
#define KIN_SHIFT_NONE (-(1 << 30)) /* raw_shift_q8 of a raw value that does not register */
#define KIN_RCMOS_F32 0x4019999Au /* 2.4f: libfreenect/OpenNI override of dcmos_rcmos_dist */

struct kin_reg {
    uint16_t raw_to_mm[2048];
    int32_t shift_q8[KIN_MM_MAX];
    /* shift_q8[raw_to_mm[raw]] for the raw values that register (0 < mm < KIN_MM_MAX), else
     * KIN_SHIFT_NONE, whose target column is negative (so never inside the image): one lookup
     * per pixel in the fused decoder (kin_decode.h) instead of two dependent ones */
    int32_t raw_shift_q8[2048];
    int32_t *x_q8; /* 640*480 target x in 1/256 px, 1280*256 = outside */
    int16_t *y;    /* 640*480 target row (before the pad offset) */
    int32_t *row_base; /* 640*480 y * 640 - target_offset: the fused decoder's target index less nx */
    uint32_t target_offset;
};

/* Exact decoding of an IEEE single to Q40; -EINVAL (naming field) for inf/nan/negative/out of
 * range or a value with bits below 2^-40. */
int kin_f32_to_q40(uint32_t bits, int64_t *q40, const char *field);
/* The two 1-D tables alone (no arena needed). */
int kin_reg_mm_table(const struct kin_calib *c, uint16_t out[2048]);
int kin_reg_shift_table(const struct kin_calib *c, int32_t out[KIN_MM_MAX]);
/* The 640x480 target table from the 29 params (x_q8, y: 640*480 each). */
void kin_reg_pixel_table(const struct kin_reg_params *p, int32_t *x_q8, int16_t *y);
int kin_reg_init(struct kin_reg *r, const struct kin_calib *c, struct avb_arena *a);
/* raw (unpacked 11-bit) -> mm, clamped to 10000, 0 = no value. */
void kin_depth_to_mm(const struct kin_reg *r, const uint16_t *raw, uint16_t *mm, size_t n);
/* raw 640x480 -> mm registered onto the RGB image, 0 where nothing maps. */
void kin_depth_register(const struct kin_reg *r, const uint16_t *raw, uint16_t *out);
#endif
