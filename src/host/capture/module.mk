# SPDX-License-Identifier: Apache-2.0
# capsynth: the Kinect capture synthesiser and its frame files (cap_synth.h, cap_frames.h; host-only,
# behind `avatarbox synth`, avb-mkscene and the tests). Headers keep the path capture/... of the
# capture module they complete (src/host is on the host include path).
MODULES += capsynth
capsynth_SRCS := $(wildcard src/host/capture/*.c)
capsynth_DEPS := capture kinect core
capsynth_LDLIBS :=
