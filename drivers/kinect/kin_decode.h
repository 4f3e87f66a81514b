/* SPDX-License-Identifier: Apache-2.0 */
/* kin_decode.h — one-pass frame decoders: each reads the packed frame once and writes only the
 * images asked for. They give exactly the bytes of the step-by-step reference functions
 * (kin_unpack.h, kin_reg.h), which stay as the reference the tests compare against bit for bit and
 * which are byte-identical to libfreenect (tests/kinect/test_kin_lfdiff.sh).
 *
 * Depth (11-bit packed, 640x480, 880 bytes per row): per row, unpack (vector byte shuffle where
 * core/simd.h has one: SSSE3+SSE4.1/AVX2 or NEON; plain C otherwise; on x86-64 the AVX2 kernels of
 * kin_decode_avx2.c are chosen at run time when the CPU has AVX2 and the build flags do not), then per pixel one lookup
 * for mm and one for the registration shift (kin_reg.raw_shift_q8), scatter into the registered
 * image (nearest wins). Rows marked damaged in info (their packets were lost and zero-filled) become
 * "no reading": raw 2047, 0 mm, nothing registered — what preprocess always did.
 *   raw, mm, reg_mm: each NULL or 640*480 uint16; mm and reg_mm need r (NULL r: raw only).
 *   mm = min(raw_to_mm[raw], 10000) as kin_depth_to_mm; reg_mm as kin_depth_register.
 * Bayer (GRBG, w x h even >= 2): libfreenect's bilinear demosaic (kin_bayer_to_rgb) computed once
 * per pixel and written as any of RGB24, BT.601 luma (77R + 150G + 29B + 128) >> 8, and dlib's grey
 * (R + G + B) / 3 truncated, without an RGB image in between. 16 pixels per vector step (SSE2 is
 * enough; 32 with the AVX2 kernels), borders in plain C.
 * The _scalar twins are the same algorithms without vectors (tests, and the figure benchmarks
 * compare against). Threads: pure functions, any thread. Memory: a 640-entry row on the stack.
 * Errors: -EINVAL (size, or mm/reg_mm without r), logged. */
#ifndef AVB_KIN_DECODE_H
#define AVB_KIN_DECODE_H
#include <stddef.h>
#include <stdint.h>
#include "kinect/kin_reg.h"
#include "kinect/kinect.h"

#define KIN_DEPTH11_ROW_BYTES (KIN_DEPTH_W * 11 / 8) /* 880 */

int kin_depth_decode(const struct kin_reg *r, const uint8_t *packed, size_t bytes, const struct kin_frame_info *info,
                     uint16_t *raw, uint16_t *mm, uint16_t *reg_mm);
int kin_depth_decode_scalar(const struct kin_reg *r, const uint8_t *packed, size_t bytes,
                            const struct kin_frame_info *info, uint16_t *raw, uint16_t *mm, uint16_t *reg_mm);
/* The unpack of kin_depth_decode without rows or damage: groups x 11 bytes of 11-bit packed depth
 * -> groups x 8 values (the kernels in use; exactly kin_unpack11_groups), reading only those bytes.
 * groups <= 0: nothing. The state machine's unpacked delivery (kin_settings.depth_u16) uses it on
 * each packet's whole groups. */
void kin_depth_unpack_groups(const uint8_t *in, uint16_t *out, int groups);
int kin_bayer_decode(const uint8_t *in, int w, int h, uint8_t *rgb, uint8_t *luma, uint8_t *avg);
int kin_bayer_decode_scalar(const uint8_t *in, int w, int h, uint8_t *rgb, uint8_t *luma, uint8_t *avg);
/* "neon", "avx2", "sse4.1", "sse2" or "scalar": what kin_depth_decode / kin_bayer_decode run. */
const char *kin_decode_simd_name(void);
/* Which kernels kin_depth_decode / kin_bayer_decode use, for tests and benchmarks: "auto" (or NULL:
 * the best the CPU has, the default), the build's own set (its kin_decode_simd_name at "auto" on a
 * CPU without AVX2, e.g. "sse2") or "avx2". 0, or -ENOTSUP when this build or CPU lacks that set
 * (nothing changed). Any thread; takes effect at the next frame. Example: kin_decode_select("sse2")
 * on an x86-64 build compares the baseline kernels with the scalar twins on an AVX2 machine. */
int kin_decode_select(const char *name);
#endif
