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
