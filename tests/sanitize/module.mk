# SPDX-License-Identifier: Apache-2.0
# make check-sanitize: every unit-test binary rebuilt with AddressSanitizer + UndefinedBehavior-
# Sanitizer in $(SAN_B) (leak checking on, any report fails the test), and the loop tests of the
# normal build under valgrind. Not part of `make test` (minutes). The binaries run from the top
# folder, so they read the models and captures of the normal build (built first).
SAN_B    ?= build/asan
SAN_OPT  ?= -O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
SAN_LDFLAGS ?= -pthread -fsanitize=address,undefined
# ThreadSanitizer tests carry their own sanitizer (tests/tsan), which cannot be combined with ASan.
SAN_TESTS = $(filter-out test_tsan_%,$(TESTS))
VALGRIND_TESTS ?= test_loop_alloc test_loop_alloc4

.PHONY: check-sanitize
check-sanitize: deps-test
	@$(MAKE) --no-print-directory tests-build
	@$(MAKE) --no-print-directory B=$(SAN_B) OPT='$(SAN_OPT)' LDFLAGS='$(SAN_LDFLAGS)' \
	    $(SAN_B)/libusb-replay.so $(SAN_B)/avatarbox $(SAN_B)/avatarbox-cv.so $(SAN_B)/lm_convert $(addprefix $(SAN_B)/tests/,$(SAN_TESTS))
	@tests/sanitize/check-sanitize.sh $(SAN_B) $(B) "$(SAN_TESTS)" "$(VALGRIND_TESTS)"
