# SPDX-License-Identifier: Apache-2.0
# detect: fixed-point Haar-cascade face detector with depth gating (src/detect/detect.h).
# The model is converted at build time from Debian's opencv-data (never committed) by
# src/host/tools/cascade_convert.c (rules in src/host/tools/module.mk).
MODULES += detect
detect_SRCS := $(wildcard src/detect/*.c)
detect_DEPS := core
detect_LDLIBS :=

# The HOG detector's float path reproduces dlib's float arithmetic to the bit: no contraction of
# a*b+c into fused multiply-adds. Its model is converted by src/host/tools (hog_convert, links dlib).
src_detect_CFLAGS += -ffp-contract=off
