# SPDX-License-Identifier: Apache-2.0
# Differential tests against Debian's libfreenect over the replay shim (tests/diff/).
$(B)/tests/diff/fk_compare: tests/diff/fk_compare.c
	@mkdir -p $(@D)
	$(CC) -std=c11 $(OPT) -g $(CWARN) -D_GNU_SOURCE -o $@ $<
EXTRA_TEST += $(B)/tests/diff/fk_compare $(B)/default-scene/INDEX.txt
SCRIPT_TESTS += tests/diff/test_diff_freenect.sh
SCRIPT_TESTS += tests/diff/test_record_replay.sh
