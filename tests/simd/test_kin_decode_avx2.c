/* SPDX-License-Identifier: Apache-2.0 */
/* test_kin_decode_avx2.c — test_kin_decode with the decoder compiled for AVX2 (the byte-shuffle
 * 11-bit unpack of core/simd.h), this object defining kin_depth_decode & co. itself, so the
 * library's SSE2 copy is not linked. SKIPs on a CPU without AVX2. */
#include "../../drivers/kinect/kin_decode.c"
int test_main(void);
#define main test_main
#include "../kinect/test_kin_decode.c"
#undef main

int main(void)
{
    if (!__builtin_cpu_supports("avx2")) { puts("skip - test_kin_decode_avx2: the CPU has no AVX2"); return 0; }
    return test_main();
}
