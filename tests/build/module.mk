# SPDX-License-Identifier: Apache-2.0
# Build configurations and the tree's shape: the kiosk build (board/host-kiosk) links only what runs
# on the box.
# test_kiosk_ldd.sh builds it (make BOARD=host-kiosk: the kiosk objects only, reused when up to date)
# and replays the default capture with it under the host build's shim.
EXTRA_TEST += $(B)/libusb-replay.so $(DEFAULT_CAPTURE)
SCRIPT_TESTS += tests/build/test_kiosk_ldd.sh
# The unit tests cross-built for aarch64 and run under qemu-user (test_aarch64.sh): a quick subset in
# make test, all of them in make test-aarch64 (which needs the host build's models and tables).
SCRIPT_TESTS += tests/build/test_aarch64.sh
.PHONY: test-aarch64
test-aarch64: deps-test
	@$(MAKE) --no-print-directory all
	@AVB_AARCH64=all tests/run.sh tests/build/test_aarch64.sh
# docs/architecture.md's route of a frame against the tree: step files, their functions, the counts.
SCRIPT_TESTS += tests/build/test_architecture_route.sh
