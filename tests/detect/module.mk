# SPDX-License-Identifier: Apache-2.0
# Detector tests: test_detect (C: blob checks, grouping, budget, box map) and test_detect_cv
# (C++/OpenCV: comparison with CascadeClassifier on the shared photos, depth gating).
DET_CV_CFLAGS := $(patsubst -I%,-isystem %,$(shell pkg-config --cflags opencv4 2>/dev/null))
DET_CV_LIBS := $(shell pkg-config --libs opencv4 2>/dev/null)
tests_detect_CXXFLAGS += $(DET_CV_CFLAGS) -I.

TESTS += test_detect
test_detect_SRCS := tests/detect/test_detect.c
test_detect_DEPS := detect core

TESTS += test_detect_cv
test_detect_cv_SRCS := tests/detect/test_detect_cv.cpp
test_detect_cv_DEPS := detect core
test_detect_cv_LDLIBS := $(DET_CV_LIBS)

BENCHES += bench_detect
bench_detect_SRCS := tests/detect/bench_detect.cpp
bench_detect_DEPS := detect faces preprocess core
bench_detect_LDLIBS := $(DET_CV_LIBS)
EXTRA_BENCH += $(B)/test-data/track/scene4-dump/INDEX.txt $(B)/test-data/faces/default-dump/INDEX.txt

# dlib's HOG detector as the oracle of the box convention the landmark model was trained on.
TESTS += test_detect_dlib
test_detect_dlib_SRCS := tests/detect/test_detect_dlib.cpp
test_detect_dlib_DEPS := detect core
test_detect_dlib_LDLIBS := $(DET_CV_LIBS) $(shell pkg-config --libs dlib-1 2>/dev/null)

# A stump cascade (haarcascade_frontalface_default, one-node trees) exercises the generic Haar
# evaluator against OpenCV in test_detect_cv; tests only.
DET_CASCADE_DEFAULT_XML ?= /usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml
$(B)/test-data/face_cascade_default.bin: $(B)/cascade_convert $(DET_CASCADE_DEFAULT_XML)
	@mkdir -p $(@D)
	@$(B)/cascade_convert $(DET_CASCADE_DEFAULT_XML) $@ 2>/dev/null
EXTRA_TEST += $(B)/test-data/face_cascade_default.bin

# HOG detector (src/detect/hog.h) against dlib's own frontal face detector: exact boxes on the
# float path, agreement of the fixed path, recall against the labelled photos vs our Haar.
TESTS += test_hog_dlib
test_hog_dlib_SRCS := tests/detect/test_hog_dlib.cpp
test_hog_dlib_DEPS := detect core
test_hog_dlib_LDLIBS := $(DET_CV_LIBS) $(shell pkg-config --libs dlib-1 2>/dev/null)

BENCHES += bench_hog
bench_hog_SRCS := tests/detect/bench_hog.cpp
bench_hog_DEPS := detect core
bench_hog_LDLIBS := $(DET_CV_LIBS) $(shell pkg-config --libs dlib-1 2>/dev/null)
