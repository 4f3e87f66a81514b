/* SPDX-License-Identifier: Apache-2.0 */
/* simd.h — the few 128-bit vector operations the pixel decoders use, one spelling for SSE2 (x86-64
 * baseline), SSSE3/SSE4.1/AVX2 (when the compiler targets them: -mavx2, -march=...) and NEON
 * (aarch64), selected at compile time by the -m flags, or by a `#pragma GCC target` placed before
 * the include (drivers/kinect/kin_decode_avx2.c compiles the decoder's kernels for AVX2 that way;
 * kin_decode.c picks them at run time). This header does no run-time dispatch itself.
 *
 *   AVB_SIMD        1 when a vector unit is used, 0 for plain C (callers keep a scalar loop)
 *   AVB_SIMD_NAME   "sse2", "sse4.1", "avx2", "neon" or "scalar" (printed by benchmarks)
 *   AVB_SIMD_TBL    1 when avb_tbl_u8 / the u32 operations exist (SSSE3 + SSE4.1, or NEON)
 *   AVB_SIMD_W      1 when the two-lane avb_w* forms of some of them exist (AVX2)
 *
 * Types: avb_v8 (16 x uint8), avb_v16 (8 x uint16), avb_v32 (4 x uint32); all are the same register
 * on x86 (__m128i) and distinct types on NEON, so the code must convert explicitly (avb_lo16 ...).
 * Semantics are exact integer ones, identical on every target (the tests compare each vector
 * routine with its scalar twin bit for bit):
 *   avb_avgt8(a, b)     (a + b) >> 1 per byte, truncating (NEON vhadd; x86 pavgb - ((a ^ b) & 1))
 *   avb_sel8(m, a, b)   m ? a : b per bit (m lanes all-ones or zero)
 *   avb_lo16/hi16(v)    bytes 0..7 / 8..15 widened to uint16
 *   avb_pack16(lo, hi)  16 x uint16 (each <= 255) -> 16 bytes
 *   avb_mulhi16(v, k)   (v * k) >> 16 per uint16 lane
 *   avb_tbl8(v, idx)    byte shuffle: out[i] = idx[i] < 16 ? v[idx[i]] : 0 (idx >= 0x80 gives 0)
 * Example: avb_avgt8 of bytes 3 and 6 is 4; avb_mulhi16(765, 21846) = 255 (= 765 / 3). */
#ifndef AVB_SIMD_H
#define AVB_SIMD_H
#include <stdint.h>

#if defined(__ARM_NEON) && defined(__aarch64__) && !defined(AVB_SIMD_OFF)
#include <arm_neon.h>
#define AVB_SIMD 1
#define AVB_SIMD_TBL 1
#define AVB_SIMD_NAME "neon"
typedef uint8x16_t avb_v8;
typedef uint16x8_t avb_v16;
typedef uint32x4_t avb_v32;
static inline avb_v8 avb_ld8(const uint8_t *p) { return vld1q_u8(p); }
static inline void avb_st8(uint8_t *p, avb_v8 v) { vst1q_u8(p, v); }
static inline avb_v8 avb_dup8(uint8_t k) { return vdupq_n_u8(k); }
static inline avb_v8 avb_avgt8(avb_v8 a, avb_v8 b) { return vhaddq_u8(a, b); }
static inline avb_v8 avb_sel8(avb_v8 m, avb_v8 a, avb_v8 b) { return vbslq_u8(m, a, b); }
static inline avb_v16 avb_lo16(avb_v8 v) { return vmovl_u8(vget_low_u8(v)); }
static inline avb_v16 avb_hi16(avb_v8 v) { return vmovl_u8(vget_high_u8(v)); }
static inline avb_v8 avb_pack16(avb_v16 lo, avb_v16 hi) { return vcombine_u8(vmovn_u16(lo), vmovn_u16(hi)); }
static inline avb_v16 avb_add16(avb_v16 a, avb_v16 b) { return vaddq_u16(a, b); }
static inline avb_v16 avb_mul16(avb_v16 a, uint16_t k) { return vmulq_n_u16(a, k); }
static inline avb_v16 avb_dup16(uint16_t k) { return vdupq_n_u16(k); }
#define avb_shr16(v, n) vshrq_n_u16((v), (n))
static inline avb_v16 avb_mulhi16(avb_v16 v, uint16_t k)
{
    uint32x4_t lo = vmull_n_u16(vget_low_u16(v), k), hi = vmull_n_u16(vget_high_u16(v), k);
    return vcombine_u16(vshrn_n_u32(lo, 16), vshrn_n_u32(hi, 16));
}
static inline void avb_st3_8(uint8_t *p, avb_v8 a, avb_v8 b, avb_v8 c)
{
    uint8x16x3_t t = { { a, b, c } };
    vst3q_u8(p, t);
}
static inline avb_v8 avb_tbl8(avb_v8 v, avb_v8 idx) { return vqtbl1q_u8(v, idx); }
static inline avb_v32 avb_as32(avb_v8 v) { return vreinterpretq_u32_u8(v); }
static inline avb_v32 avb_mul32(avb_v32 a, avb_v32 b) { return vmulq_u32(a, b); }
static inline avb_v32 avb_and32(avb_v32 a, uint32_t k) { return vandq_u32(a, vdupq_n_u32(k)); }
#define avb_shr32(v, n) vshrq_n_u32((v), (n))
static inline avb_v32 avb_ld32(const uint32_t *p) { return vld1q_u32(p); }
/* 8 x uint32 (each < 65536) -> 8 x uint16 */
static inline void avb_st16_from32(uint16_t *p, avb_v32 lo, avb_v32 hi) { vst1q_u16(p, vcombine_u16(vmovn_u32(lo), vmovn_u32(hi))); }

#elif defined(__SSE2__) && !defined(AVB_SIMD_OFF)
#include <emmintrin.h>
#if defined(__SSSE3__) && defined(__SSE4_1__)
#include <smmintrin.h>
#include <tmmintrin.h>
#define AVB_SIMD_TBL 1
#ifdef __AVX2__
#define AVB_SIMD_NAME "avx2"
#else
#define AVB_SIMD_NAME "sse4.1"
#endif
#else
#define AVB_SIMD_TBL 0
#define AVB_SIMD_NAME "sse2"
#endif
#define AVB_SIMD 1
typedef __m128i avb_v8;
typedef __m128i avb_v16;
typedef __m128i avb_v32;
static inline avb_v8 avb_ld8(const uint8_t *p) { return _mm_loadu_si128((const __m128i *)(const void *)p); }
static inline void avb_st8(uint8_t *p, avb_v8 v) { _mm_storeu_si128((__m128i *)(void *)p, v); }
static inline avb_v8 avb_dup8(uint8_t k) { return _mm_set1_epi8((char)k); }
static inline avb_v8 avb_avgt8(avb_v8 a, avb_v8 b)
{
    return _mm_sub_epi8(_mm_avg_epu8(a, b), _mm_and_si128(_mm_xor_si128(a, b), _mm_set1_epi8(1)));
}
static inline avb_v8 avb_sel8(avb_v8 m, avb_v8 a, avb_v8 b) { return _mm_or_si128(_mm_and_si128(m, a), _mm_andnot_si128(m, b)); }
/* The 16-bit lane operations, one definition for the 128- and the 256-bit sets (the same
 * intrinsics by prefix): W the name's infix ("" or w), V8 / V16 the types, M the intrinsic
 * prefix, Z the zero vector. */
#define AVB_X86_LANE16_OPS(W, V8, V16, M, Z)                                                         \
    static inline V16 avb_##W##lo16(V8 v) { return M##_unpacklo_epi8(v, Z); }                      \
    static inline V16 avb_##W##hi16(V8 v) { return M##_unpackhi_epi8(v, Z); }                      \
    static inline V8 avb_##W##pack16(V16 lo, V16 hi) { return M##_packus_epi16(lo, hi); }          \
    static inline V16 avb_##W##add16(V16 a, V16 b) { return M##_add_epi16(a, b); }                \
    static inline V16 avb_##W##mul16(V16 a, uint16_t k) { return M##_mullo_epi16(a, M##_set1_epi16((short)k)); } \
    static inline V16 avb_##W##dup16(uint16_t k) { return M##_set1_epi16((short)k); }              \
    static inline V16 avb_##W##mulhi16(V16 v, uint16_t k) { return M##_mulhi_epu16(v, M##_set1_epi16((short)k)); }
AVB_X86_LANE16_OPS(, avb_v8, avb_v16, _mm, _mm_setzero_si128())
#define avb_shr16(v, n) _mm_srli_epi16((v), (n))
#if defined(__SSSE3__) && defined(__SSE4_1__)
/* 3-way byte interleave by shuffles: output byte q takes byte q / 3 of a, b or c (q % 3 = 0, 1, 2);
 * each 16-byte third k of the output ORs one shuffle of each input, avb_st3_mask[k][input]
 * (0x80 lanes give 0). */
static const uint8_t avb_st3_mask[3][3][16] = {
    { { 0, 0x80, 0x80, 1, 0x80, 0x80, 2, 0x80, 0x80, 3, 0x80, 0x80, 4, 0x80, 0x80, 5 },
      { 0x80, 0, 0x80, 0x80, 1, 0x80, 0x80, 2, 0x80, 0x80, 3, 0x80, 0x80, 4, 0x80, 0x80 },
      { 0x80, 0x80, 0, 0x80, 0x80, 1, 0x80, 0x80, 2, 0x80, 0x80, 3, 0x80, 0x80, 4, 0x80 } },
    { { 0x80, 0x80, 6, 0x80, 0x80, 7, 0x80, 0x80, 8, 0x80, 0x80, 9, 0x80, 0x80, 10, 0x80 },
      { 5, 0x80, 0x80, 6, 0x80, 0x80, 7, 0x80, 0x80, 8, 0x80, 0x80, 9, 0x80, 0x80, 10 },
      { 0x80, 5, 0x80, 0x80, 6, 0x80, 0x80, 7, 0x80, 0x80, 8, 0x80, 0x80, 9, 0x80, 0x80 } },
    { { 0x80, 11, 0x80, 0x80, 12, 0x80, 0x80, 13, 0x80, 0x80, 14, 0x80, 0x80, 15, 0x80, 0x80 },
      { 0x80, 0x80, 11, 0x80, 0x80, 12, 0x80, 0x80, 13, 0x80, 0x80, 14, 0x80, 0x80, 15, 0x80 },
      { 10, 0x80, 0x80, 11, 0x80, 0x80, 12, 0x80, 0x80, 13, 0x80, 0x80, 14, 0x80, 0x80, 15 } },
};
static inline void avb_st3_8(uint8_t *p, avb_v8 a, avb_v8 b, avb_v8 c)
{
    const uint8_t (*m)[3][16] = avb_st3_mask;
    for (int k = 0; k < 3; k++) {
        __m128i v = _mm_or_si128(_mm_shuffle_epi8(a, _mm_loadu_si128((const __m128i *)(const void *)m[k][0])),
                                 _mm_shuffle_epi8(b, _mm_loadu_si128((const __m128i *)(const void *)m[k][1])));
        v = _mm_or_si128(v, _mm_shuffle_epi8(c, _mm_loadu_si128((const __m128i *)(const void *)m[k][2])));
        _mm_storeu_si128((__m128i *)(void *)(p + 16 * k), v);
    }
}
#else
static inline void avb_st3_8(uint8_t *p, avb_v8 a, avb_v8 b, avb_v8 c)
{
    /* SSE2 has no 3-way byte interleave: through memory (the compiler keeps it in L1) */
    _Alignas(16) uint8_t t[3][16];
    _mm_store_si128((__m128i *)(void *)t[0], a);
    _mm_store_si128((__m128i *)(void *)t[1], b);
    _mm_store_si128((__m128i *)(void *)t[2], c);
    for (int i = 0; i < 16; i++) { p[3 * i] = t[0][i]; p[3 * i + 1] = t[1][i]; p[3 * i + 2] = t[2][i]; }
}
#endif
#if AVB_SIMD_TBL
static inline avb_v8 avb_tbl8(avb_v8 v, avb_v8 idx) { return _mm_shuffle_epi8(v, idx); }
static inline avb_v32 avb_as32(avb_v8 v) { return v; }
static inline avb_v32 avb_mul32(avb_v32 a, avb_v32 b) { return _mm_mullo_epi32(a, b); }
static inline avb_v32 avb_and32(avb_v32 a, uint32_t k) { return _mm_and_si128(a, _mm_set1_epi32((int)k)); }
#define avb_shr32(v, n) _mm_srli_epi32((v), (n))
static inline avb_v32 avb_ld32(const uint32_t *p) { return _mm_loadu_si128((const __m128i *)(const void *)p); }
static inline void avb_st16_from32(uint16_t *p, avb_v32 lo, avb_v32 hi) { _mm_storeu_si128((__m128i *)(void *)p, _mm_packus_epi32(lo, hi)); }
#endif
#ifdef __AVX2__
#include <immintrin.h>
/* Two 128-bit lanes side by side (AVX2 only; AVB_SIMD_W): every operation works on each lane as the
 * 128-bit one does (avb_wtbl8 shuffles within a lane; avb_wst16_from32 packs lane by lane). */
#define AVB_SIMD_W 1
typedef __m256i avb_w8;
typedef __m256i avb_w32;
static inline avb_w8 avb_wld8x2(const uint8_t *lo, const uint8_t *hi)
{
    return _mm256_inserti128_si256(_mm256_castsi128_si256(_mm_loadu_si128((const __m128i *)(const void *)lo)),
                                   _mm_loadu_si128((const __m128i *)(const void *)hi), 1);
}
static inline avb_w8 avb_wdup8x16(const uint8_t *p) { return avb_wld8x2(p, p); }
static inline avb_w32 avb_wdup32x4(const uint32_t *p) { return avb_wld8x2((const uint8_t *)p, (const uint8_t *)p); }
static inline avb_w8 avb_wtbl8(avb_w8 v, avb_w8 idx) { return _mm256_shuffle_epi8(v, idx); }
static inline avb_w32 avb_wmul32(avb_w32 a, avb_w32 b) { return _mm256_mullo_epi32(a, b); }
static inline avb_w32 avb_wand32(avb_w32 a, uint32_t k) { return _mm256_and_si256(a, _mm256_set1_epi32((int)k)); }
#define avb_wshr32(v, n) _mm256_srli_epi32((v), (n))
/* each 32-bit lane of a shifted right by the count in the same lane of n (0..31) */
static inline avb_w32 avb_wshrv32(avb_w32 a, avb_w32 n) { return _mm256_srlv_epi32(a, n); }
/* The byte and 16-bit operations of the 128-bit set, on 32 bytes (each 128-bit lane as the
 * 128-bit operation does it: avb_wlo16/avb_wpack16 widen and narrow within a lane, so a pack of
 * the two halves gives the bytes back in load order). */
typedef __m256i avb_w16;
static inline avb_w8 avb_wld8(const uint8_t *p) { return _mm256_loadu_si256((const __m256i *)(const void *)p); }
static inline void avb_wst8(uint8_t *p, avb_w8 v) { _mm256_storeu_si256((__m256i *)(void *)p, v); }
static inline avb_w8 avb_wavgt8(avb_w8 a, avb_w8 b)
{
    return _mm256_sub_epi8(_mm256_avg_epu8(a, b), _mm256_and_si256(_mm256_xor_si256(a, b), _mm256_set1_epi8(1)));
}
static inline avb_w8 avb_wsel8(avb_w8 m, avb_w8 a, avb_w8 b) { return _mm256_blendv_epi8(b, a, m); }
AVB_X86_LANE16_OPS(w, avb_w8, avb_w16, _mm256, _mm256_setzero_si256())
#define avb_wshr16(v, n) _mm256_srli_epi16((v), (n))
/* avb_st3_8 of each lane: the low lanes' 48 interleaved bytes at p, the high lanes' at p + 48 */
static inline void avb_wst3_8(uint8_t *p, avb_w8 a, avb_w8 b, avb_w8 c)
{
    const uint8_t (*m)[3][16] = avb_st3_mask;
    for (int k = 0; k < 3; k++) {
        __m256i v = _mm256_or_si256(_mm256_shuffle_epi8(a, _mm256_broadcastsi128_si256(_mm_loadu_si128((const __m128i *)(const void *)m[k][0]))),
                                    _mm256_shuffle_epi8(b, _mm256_broadcastsi128_si256(_mm_loadu_si128((const __m128i *)(const void *)m[k][1]))));
        v = _mm256_or_si256(v, _mm256_shuffle_epi8(c, _mm256_broadcastsi128_si256(_mm_loadu_si128((const __m128i *)(const void *)m[k][2]))));
        _mm_storeu_si128((__m128i *)(void *)(p + 16 * k), _mm256_castsi256_si128(v));
        _mm_storeu_si128((__m128i *)(void *)(p + 48 + 16 * k), _mm256_extracti128_si256(v, 1));
    }
}
/* per lane: 4 x uint32 of lo then 4 of hi (each < 65536) -> 8 x uint16; 16 stored */
static inline void avb_wst16_from32(uint16_t *p, avb_w32 lo, avb_w32 hi) { _mm256_storeu_si256((__m256i *)(void *)p, _mm256_packus_epi32(lo, hi)); }
#else
#define AVB_SIMD_W 0
#endif

#else
#define AVB_SIMD 0
#define AVB_SIMD_TBL 0
#define AVB_SIMD_NAME "scalar"
#endif
#ifndef AVB_SIMD_W
#define AVB_SIMD_W 0
#endif
#endif
