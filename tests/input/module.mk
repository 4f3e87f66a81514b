# SPDX-License-Identifier: Apache-2.0
# The OpenCV edge (src/input): size limits before decoding, no exception into C, a folder skips a
# bad image, a damaged video frame is skipped.
TESTS += test_input
test_input_SRCS := tests/input/test_input.c
test_input_DEPS := input core
