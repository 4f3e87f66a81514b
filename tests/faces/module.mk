# SPDX-License-Identifier: Apache-2.0
# The faces command end to end (tests/faces/).
$(B)/tests/faces/pgm_patch: tests/faces/pgm_patch.c
	@mkdir -p $(@D)
	$(CC) -std=c11 $(OPT) $(CWARN) -o $@ $<
EXTRA_TEST += $(B)/tests/faces/pgm_patch
SCRIPT_TESTS += tests/faces/test_faces_cmd.sh
SCRIPT_TESTS += tests/faces/test_run_input.sh
SCRIPT_TESTS += tests/faces/test_faces_golden.sh
SCRIPT_TESTS += tests/faces/test_run_realtime.sh

# Depth proposals on the synthetic Kinect scenes (registered depth dumped from the captures).
tests_faces_CFLAGS += -DFACES_BUILD_DIR='"$(B)"'
TESTS += test_faces_propose
test_faces_propose_SRCS := tests/faces/test_faces_propose.c
test_faces_propose_DEPS := faces preprocess
# The default capture's first 120 frames as the loop sees them (registered depth + RGB).
$(B)/test-data/faces/default-dump/INDEX.txt: $(DEFAULT_CAPTURE) | $(B)/avatarbox
	@rm -rf $(@D) $(@D).tmp && mkdir -p $(dir $(@D))
	$(B)/avatarbox dump $< $(@D).tmp --depth registered --frames 120 >/dev/null
	mv $(@D).tmp $(@D)
EXTRA_TEST += $(B)/test-data/faces/default-dump/INDEX.txt $(B)/test-data/track/scene4-dump/INDEX.txt
TESTS += test_faces_reid
test_faces_reid_SRCS := tests/faces/test_faces_reid.c
test_faces_reid_DEPS := faces preprocess
