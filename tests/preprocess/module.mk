# SPDX-License-Identifier: Apache-2.0
TESTS += test_preprocess
test_preprocess_SRCS := tests/preprocess/test_preprocess.c
test_preprocess_DEPS := preprocess capsynth
