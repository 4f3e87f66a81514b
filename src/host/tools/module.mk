# SPDX-License-Identifier: Apache-2.0
# Build-time converters (host tools, plain C): Debian's model files -> our blobs in build/models,
# and the decoded canonical face mesh -> the pose table build/pose/canon68.c. A kiosk build reads
# these products from the host build (board/host-kiosk/board.mk).

# OpenCV cascade XML -> fixed-point detector blob (no OpenCV: the XML is parsed here).
PROGS += cascade_convert
cascade_convert_SRCS := src/host/tools/cascade_convert.c
cascade_convert_DEPS := detect core

# Each converter prints one summary line naming its input and output (a progress bar before it
# when stderr is a terminal, nothing else in a log: src/core/progress.h) and writes OUT.tmp, then
# renames it.
# CASCADE_RULE(blob, xml): one OpenCV cascade XML -> one blob in build/models.
define CASCADE_RULE
$(B)/models/$(1): $(B)/cascade_convert $(2)
	@mkdir -p $$(@D)
	@$(B)/cascade_convert $(2) $$@
EXTRA_ALL += $(B)/models/$(1)
endef
DET_CASCADE_XML ?= /usr/share/opencv4/haarcascades/haarcascade_frontalface_alt2.xml
$(eval $(call CASCADE_RULE,face_cascade.bin,$(DET_CASCADE_XML)))
# The LBP alternative (about 4x less work per frame than alt2 in OpenCV; same evaluator API).
DET_CASCADE_LBP_XML ?= /usr/share/opencv4/lbpcascades/lbpcascade_frontalface_improved.xml
$(eval $(call CASCADE_RULE,face_cascade_lbp.bin,$(DET_CASCADE_LBP_XML)))

# dlib's 68-point model -> build/models/lm68.bin (compact, product) and lm68_ref.bin (+ float
# section, for the reference path in tests and benchmarks).
PROGS += lm_convert
lm_convert_SRCS := src/host/tools/lm_convert.c
lm_convert_DEPS := landmarks core

LM_DAT ?= /usr/share/dlib/shape_predictor_68_face_landmarks.dat
EXTRA_ALL += $(B)/models/lm68.bin
EXTRA_ALL += $(B)/models/lm68_ref.bin   # `avatarbox faces` prints the float path too

$(B)/models/lm68.bin: $(LM_DAT) $(B)/lm_convert
	@mkdir -p $(@D)
	@$(B)/lm_convert $(LM_DAT) $@

$(B)/models/lm68_ref.bin: $(LM_DAT) $(B)/lm_convert
	@mkdir -p $(@D)
	@$(B)/lm_convert --float $(LM_DAT) $@

# The canonical 3D face (pose_canon68, module posecanon of src/pose/module.mk), generated from the
# decoded MediaPipe mesh (build/mesh/face468.obj + vtx68.txt, written by the basis rule of
# src/host/basisgen/module.mk).
PROGS += pose_canongen
pose_canongen_SRCS := src/host/tools/pose_canongen.c
pose_canongen_DEPS :=

# When the decoded mesh is there, the table depends on it alone (a relinked blendtool does not
# regenerate the basis on our behalf); otherwise the basis rule is run first to write it.
POSE_BASIS_BLOB := $(or $(BASIS_BLOB),$(B)/basis/face.avbs)
POSE_MESH := $(B)/mesh/face468.obj $(B)/mesh/vtx68.txt
ifeq ($(wildcard $(POSE_MESH)),$(POSE_MESH))
$(B)/pose/canon68.c: $(B)/pose_canongen $(POSE_MESH)
else
$(B)/pose/canon68.c: $(B)/pose_canongen | $(POSE_BASIS_BLOB)
endif
$(B)/pose/canon68.c:
	@mkdir -p $(@D)
	$(B)/pose_canongen $(B)/mesh/face468.obj $(B)/mesh/vtx68.txt $@

# dlib's HOG frontal face detector (compiled into libdlib) -> build/models/face_hog.bin: a host
# program that links dlib asks it for its filters and writes our blob (src/detect/hog_blob.h).
PROGS += hog_convert
hog_convert_SRCS := src/host/tools/hog_convert.cpp
hog_convert_DEPS := core
hog_convert_LDLIBS := $(shell pkg-config --libs dlib-1 2>/dev/null)

$(B)/models/face_hog.bin: $(B)/hog_convert
	@mkdir -p $(@D)
	@$(B)/hog_convert $@
EXTRA_ALL += $(B)/models/face_hog.bin
