/* SPDX-License-Identifier: Apache-2.0 */
/* kin_decode_avx2.c — the decoder's vector kernels (kin_decode_vec.h) compiled for AVX2 (which
 * brings the SSSE3 byte shuffle and the SSE4.1 32-bit multiply of the 11-bit unpack), for the
 * run-time choice in kin_decode.c. Only ever called when the CPU reports AVX2. Empty elsewhere. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(AVB_SIMD_OFF)
#pragma GCC target("avx2")
#include "kinect/kin_decode_vec.h"

const struct kin_vec_ops kin_vec_avx2 = KIN_VEC_OPS_HERE;
#else
typedef int kin_decode_avx2_empty; /* ISO C: a translation unit declares something */
#endif
