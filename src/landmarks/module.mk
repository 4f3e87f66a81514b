# SPDX-License-Identifier: Apache-2.0
# landmarks: 68-point ERT face landmarks (docs/landmarks.md). The dlib model is converted at build
# time (never committed) by src/host/tools/lm_convert.c (rules in src/host/tools/module.mk):
# build/models/lm68.bin (compact, product) and lm68_ref.bin (+ float section, for the reference
# path in tests and benchmarks).
MODULES += landmarks
landmarks_SRCS := $(wildcard src/landmarks/*.c)
landmarks_DEPS := core
landmarks_LDLIBS :=
