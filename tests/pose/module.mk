# SPDX-License-Identifier: Apache-2.0
# Pose tests (tests/pose): synthetic captures of the canonical mesh with known pose, the double
# reference (ref_pose.c), the fixed-point pieces, and the no-allocation contract.
tests_pose_CFLAGS += -DPOSE_BUILD_DIR='"$(B)"'

TESTS += test_pose
test_pose_SRCS := tests/pose/test_pose.c tests/pose/ref_pose.c tests/pose/synth.c tests/support/alloc_count.c
test_pose_DEPS := pose posecanon

BENCHES += bench_pose
bench_pose_SRCS := tests/pose/bench_pose.c tests/pose/ref_pose.c tests/pose/synth.c
bench_pose_DEPS := pose posecanon
