# scene: the embedded default capture that `make run` replays, built from Debian inputs only:
# skimage's astronaut.png (python3-skimage .deb, unpacked, never installed) -> avb-mkscene (OpenCV,
# build-time tool) -> frames with a synthetic depth surface -> `avatarbox synth` -> the capture.
PROGS += avb-mkscene
avb-mkscene_SRCS := src/tools/mkscene.cpp
avb-mkscene_MODS := landmarks detect kinect capture core
avb-mkscene_LDLIBS := $(shell pkg-config --libs opencv4 2>/dev/null)
src_tools_CXXFLAGS += $(shell pkg-config --cflags opencv4 2>/dev/null)

DEFAULT_FRAMES ?= 150
DEFAULT_CAPTURE := $(B)/default-capture.pcap
# The scene fits the canonical face mesh (basis build) to the photograph with our landmark model.
SCENE_INPUTS := $(B)/models/lm68.bin $(B)/models/face_cascade.bin $(or $(BASIS_BLOB),$(B)/basis/face.avbs)
$(B)/default-scene/INDEX.txt: src/tools/mkscene.cpp src/tools/default-capture.sh | $(B)/avb-mkscene $(SCENE_INPUTS)
	src/tools/default-capture.sh scene $(B)
# The capture depends on the scene, not on every relink of avatarbox (order-only); it is written
# under a temporary name and renamed, so a replay that has the old one mapped is not disturbed.
$(DEFAULT_CAPTURE): $(B)/default-scene/INDEX.txt | $(B)/avatarbox
	$(B)/avatarbox synth --force $@.tmp --depth $(B)/default-scene --rgb $(B)/default-scene --frames $(DEFAULT_FRAMES) --faults /dev/null
	mv $@.tmp $@
EXTRA_ALL += $(DEFAULT_CAPTURE)
