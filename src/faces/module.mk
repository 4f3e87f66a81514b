# SPDX-License-Identifier: Apache-2.0
# faces: the face stages wired for the loop (detect -> landmarks -> track -> pose), src/faces/faces.h.
MODULES += faces
faces_SRCS := $(wildcard src/faces/*.c)
faces_DEPS := track detect landmarks pose posecanon core
