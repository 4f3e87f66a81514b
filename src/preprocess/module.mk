# SPDX-License-Identifier: Apache-2.0
# preprocess: Kinect frames -> raw/mm/registered depth, grey and RGB images (pipeline stage 1).
MODULES += preprocess
preprocess_SRCS := $(wildcard src/preprocess/*.c)
preprocess_DEPS := kinect core
