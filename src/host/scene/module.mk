# SPDX-License-Identifier: Apache-2.0
# scene: the embedded default capture that `make run` replays, built from Debian inputs only:
# skimage's astronaut.png (python3-skimage .deb, unpacked, never installed) -> avb-mkscene (OpenCV,
# build-time tool, src/host/scene/mkscene.cpp) -> frames with a synthetic depth surface -> `avatarbox synth` -> the capture.
PROGS += avb-mkscene
avb-mkscene_SRCS := src/host/scene/mkscene.cpp src/host/scene/scene_face.cpp src/host/scene/scene_script.c
avb-mkscene_DEPS := landmarks detect kinect capsynth blend core
avb-mkscene_LDLIBS := $(shell pkg-config --libs opencv4 2>/dev/null)
src_host_scene_CXXFLAGS += $(shell pkg-config --cflags opencv4 2>/dev/null)

# The capture plays the default script once: 14 s at 30 fps (src/host/scene/default.script).
DEFAULT_SCRIPT := src/host/scene/default.script
DEFAULT_FRAMES ?= 420
DEFAULT_CAPTURE := $(B)/default-capture.pcap
# The scene fits the canonical face mesh (basis build) to the photograph with our landmark model.
SCENE_INPUTS := $(B)/models/lm68.bin $(B)/models/face_cascade.bin $(or $(BASIS_BLOB),$(B)/basis/face.avbs)
$(B)/default-scene/INDEX.txt: src/host/scene/mkscene.cpp src/host/scene/scene_face.cpp src/host/scene/scene_script.c src/host/scene/default-capture.sh $(DEFAULT_SCRIPT) | $(B)/avb-mkscene $(SCENE_INPUTS)
	src/host/scene/default-capture.sh scene $(B)
# The capture depends on the scene, not on every relink of avatarbox (order-only); it is written
# under a temporary name and renamed, so a replay that has the old one mapped is not disturbed.
$(DEFAULT_CAPTURE): $(B)/default-scene/INDEX.txt | $(B)/avatarbox
	$(B)/avatarbox synth --force $@.tmp --depth $(B)/default-scene --rgb $(B)/default-scene --frames $(DEFAULT_FRAMES) --faults /dev/null
	mv $@.tmp $@
EXTRA_ALL += $(DEFAULT_CAPTURE)

# The AU evaluator and plotter: an estimate (OpenFace-style CSV) against a scene's ground truth.
PROGS += avb-au-eval
avb-au-eval_SRCS := src/host/scene/au_eval.c src/host/scene/au_csv.c
avb-au-eval_DEPS :=
PROGS += avb-au-plot
avb-au-plot_SRCS := src/host/scene/au_plot.cpp src/host/scene/au_csv.c
avb-au-plot_DEPS :=
avb-au-plot_LDLIBS := $(shell pkg-config --libs opencv4 2>/dev/null)
# The video frames at the peaks of an estimate, as thumbnails with the landmarks (decoded through src/host/input).
PROGS += avb-au-frames
avb-au-frames_SRCS := src/host/scene/au_frames.cpp src/host/scene/au_csv.c
avb-au-frames_DEPS := input core
avb-au-frames_LDLIBS := $(shell pkg-config --libs opencv4 2>/dev/null)

# `make run`, after the loop: the AUs of $(B)/run-au.csv (the run target's --au-csv) against the
# default scene's truth, plotted to $(B)/au-plot.png, with one line of r per scripted target from
# avb-au-eval. Skipped, saying so, when RUN_ARGS names another source (the truth would not apply).
RUN_AU_CSV := $(B)/run-au.csv
.PHONY: run-au-plot
run-au-plot:
	@src/host/scene/run-au-plot.sh $(B) $(RUN_AU_CSV) $(B)/au-plot.png $(RUN_ARGS)
RUN_AFTER += run-au-plot

# Expression sequences with ground truth for the astronaut and the LFPW photographs (shared data;
# skipped with a message without it): make expr-sequences [EXPR_N=5] [CAPTURE=1]
EXPR_N ?= 5
.PHONY: expr-sequences
expr-sequences: all
	src/host/scene/expr-sequences.sh $(B)/expr-sequences $(EXPR_N)
