# SPDX-License-Identifier: Apache-2.0
# cvload: input.h and pv_video.h for build/avatarbox and build/blendtool, forwarding to the plugin
# build/avatarbox-cv.so (src/host/input and src/host/preview/pv_video.cpp with OpenCV), loaded at
# the first call: programs that never decode a file do not load OpenCV (cv_load.c says why).
# Programs that link modules input or pvvideo directly (tests, tools) keep linking OpenCV.
MODULES += cvload
cvload_SRCS := src/host/cvload/cv_load.c
cvload_DEPS := core
cvload_LDLIBS := -ldl
# `avatarbox version` names the OpenCV the plugin was built against without loading it.
$(B)/obj/src/host/cvload/cv_load.o: CPPFLAGS += -DAVB_OPENCV_VERSION='"$(or $(shell pkg-config --modversion opencv4 2>/dev/null),unknown)"'
SHLIBS += avatarbox-cv
avatarbox-cv_SRCS := src/host/input/input.cpp src/host/preview/pv_video.cpp
avatarbox-cv_DEPS := core
# recursive: input_LDLIBS and pvvideo_LDLIBS are set by module.mk files included after this one
avatarbox-cv_LDLIBS = -Wl,-Bsymbolic -Wl,-z,defs $(input_LDLIBS) $(pvvideo_LDLIBS)
