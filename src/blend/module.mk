# SPDX-License-Identifier: Apache-2.0
# blend: the runtime blendshape basis (blob loader), fixed-point evaluation v = v0 + sum w dv for up
# to 4 faces, and the scripted weight schedule. Loop code: no allocation after init, no stdio.
MODULES += blend
blend_SRCS := $(wildcard src/blend/*.c)
blend_DEPS := core
blend_LDLIBS :=
# The delta sum is a plain int16 x int32 multiply-add loop; -O3 lets GCC vectorise it (NEON on the
# Pi, SSE2/AVX2 on the PC) without intrinsics.
src_blend_CFLAGS += -O3
