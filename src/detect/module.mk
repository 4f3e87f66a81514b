# detect: fixed-point Haar-cascade face detector with depth gating (src/detect/detect.h).
# The model is converted at build time from Debian's opencv-data (never committed).
MODULES += detect
detect_SRCS := $(wildcard src/detect/*.c)
detect_LDLIBS :=

# Build-time converter OpenCV cascade XML -> fixed-point blob (plain C, no OpenCV).
PROGS += cascade_convert
cascade_convert_SRCS := src/tools/cascade_convert.c
cascade_convert_MODS := detect core

DET_CASCADE_XML ?= /usr/share/opencv4/haarcascades/haarcascade_frontalface_alt2.xml
$(B)/models/face_cascade.bin: $(B)/cascade_convert $(DET_CASCADE_XML)
	@mkdir -p $(@D)
	@echo "  CASCADE $(DET_CASCADE_XML) -> $@"
	@$(B)/cascade_convert $(DET_CASCADE_XML) $@
EXTRA_ALL += $(B)/models/face_cascade.bin

# The LBP alternative (about 4x less work per frame than alt2 in OpenCV; same evaluator API).
DET_CASCADE_LBP_XML ?= /usr/share/opencv4/lbpcascades/lbpcascade_frontalface_improved.xml
$(B)/models/face_cascade_lbp.bin: $(B)/cascade_convert $(DET_CASCADE_LBP_XML)
	@mkdir -p $(@D)
	@echo "  CASCADE $(DET_CASCADE_LBP_XML) -> $@"
	@$(B)/cascade_convert $(DET_CASCADE_LBP_XML) $@
EXTRA_ALL += $(B)/models/face_cascade_lbp.bin

# HOG detector (hog.h): dlib's own frontal face detector, converted at build time by a host tool
# that links dlib (only on the host board; a cross-build copies build/models/face_hog.bin over).
# Float path to the bit of dlib's float arithmetic: no contraction of a*b+c into fused multiply-adds.
src_detect_CFLAGS += -ffp-contract=off
ifeq ($(BOARD_NAME),linux-pc)
PROGS += hog_convert
hog_convert_SRCS := src/tools/hog_convert.cpp
hog_convert_MODS := core
hog_convert_LDLIBS := $(shell pkg-config --libs dlib-1 2>/dev/null)

$(B)/models/face_hog.bin: $(B)/hog_convert
	@mkdir -p $(@D)
	@echo "  HOG dlib get_frontal_face_detector -> $@"
	@$(B)/hog_convert $@.tmp && mv $@.tmp $@
EXTRA_ALL += $(B)/models/face_hog.bin
endif
