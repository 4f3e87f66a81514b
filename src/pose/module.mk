# pose: 3D lift of the 68 landmarks with registered depth and the rigid head pose (src/pose/pose.h):
# weighted Kabsch by Horn's quaternion method with depth, Gauss-Newton PnP without, fixed point.
MODULES += pose
pose_SRCS := src/pose/pose.c src/pose/pose_la.c src/pose/pose_kabsch.c src/pose/pose_pnp.c
pose_LDLIBS :=

# posecanon: the canonical 3D face (pose_canon68), generated from the blendshape stage's decoded
# MediaPipe mesh (build/mesh/face468.obj + vtx68.txt, written by the basis rule of
# src/basisgen/module.mk) into build/pose/canon68.c. Link it next to pose.
PROGS += pose_canongen
pose_canongen_SRCS := src/pose/tool/pose_canongen.c
pose_canongen_MODS :=

MODULES += posecanon
posecanon_SRCS := $(B)/pose/canon68.c
posecanon_LDLIBS :=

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
