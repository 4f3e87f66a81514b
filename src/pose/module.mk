# SPDX-License-Identifier: Apache-2.0
# pose: 3D lift of the 68 landmarks with registered depth and the rigid head pose (src/pose/pose.h):
# weighted Kabsch by Horn's quaternion method with depth, Gauss-Newton PnP without, fixed point.
MODULES += pose
pose_SRCS := src/pose/pose.c src/pose/pose_la.c src/pose/pose_kabsch.c src/pose/pose_pnp.c
pose_DEPS := landmarks core
pose_LDLIBS :=

# posecanon: the canonical 3D face (pose_canon68), a C table generated at build time by a host tool
# (src/host/tools/module.mk) into $(HOST_B)/pose/canon68.c. Link it next to pose. A kiosk build
# compiles the host build's table, and has the host build make it when it is missing.
MODULES += posecanon
posecanon_SRCS := $(HOST_B)/pose/canon68.c
posecanon_LDLIBS :=
ifeq ($(KIOSK),1)
$(HOST_B)/pose/canon68.c:
	$(MAKE) --no-print-directory BOARD=$(HOST_BOARD) B=$(HOST_B) $@
endif
