# SPDX-License-Identifier: Apache-2.0
# Landmark tests (tests/landmarks): unit tests on synthetic models and the converted blob, and the
# dlib oracle comparison on ../shared/data/faces. lm_oracle is the C++ dlib side (a test tool; dlib is
# header-only here, so -O3 -DNDEBUG builds dlib itself that way: the peer of the benchmark).
LM_ORACLE := $(B)/tools/lm_oracle
EXTRA_TEST += $(LM_ORACLE)
tests_landmarks_CFLAGS += -DLM_BUILD_DIR='"$(B)"' -DLM_DAT_PATH='"$(LM_DAT)"'

$(LM_ORACLE): tests/landmarks/lm_oracle.cpp
	@mkdir -p $(@D)
	$(CXX) -std=c++17 -O3 -DNDEBUG -Wall -Wextra -Werror $$(pkg-config --cflags dlib-1 opencv4) -o $@ $< \
	    $$(pkg-config --libs dlib-1 opencv4)

TESTS += test_landmarks
test_landmarks_SRCS := tests/landmarks/test_landmarks.c tests/landmarks/lm_testdata.c
test_landmarks_DEPS := landmarks core

TESTS += test_landmarks_dlib
test_landmarks_dlib_SRCS := tests/landmarks/test_landmarks_dlib.c tests/landmarks/lm_testdata.c
test_landmarks_dlib_DEPS := landmarks core

BENCHES += bench_landmarks
bench_landmarks_SRCS := tests/landmarks/bench_landmarks.c tests/landmarks/lm_testdata.c
bench_landmarks_DEPS := landmarks core

# how compressible the leaves are, against dlib (a study, run by hand: build/bench/lm_leaf_study)
BENCH_TOOLS += lm_leaf_study
lm_leaf_study_SRCS := tests/landmarks/lm_leaf_study.c tests/landmarks/lm_testdata.c
lm_leaf_study_DEPS := landmarks core
