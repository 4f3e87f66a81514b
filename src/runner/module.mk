# SPDX-License-Identifier: Apache-2.0
# runner: the stage runner (src/runner/runner.h): one frame through preprocess, the face stages and
# the blend stage, the result published through a triple buffer. Every command that runs the face
# pipeline goes through it.
MODULES += runner
runner_SRCS := $(wildcard src/runner/*.c)
runner_DEPS := preprocess faces au blend kinect core
