# SPDX-License-Identifier: Apache-2.0
# The vector code paths the default x86-64 build (SSE2) does not select, compiled here with the
# flags that select them and run when the CPU has them (each test SKIPs otherwise).
tests_simd_CFLAGS += -mavx2
ifneq ($(filter x86_64 amd64,$(shell uname -m)),)
TESTS += test_kin_decode_avx2
test_kin_decode_avx2_SRCS := tests/simd/test_kin_decode_avx2.c
test_kin_decode_avx2_DEPS := kinect capsynth core
endif
SCRIPT_TESTS += tests/simd/test_neon_qemu.sh
