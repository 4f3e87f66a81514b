# SPDX-License-Identifier: Apache-2.0
# Installation and packages (pkg/module.mk, docs/install.md): a staged make install run from / and a
# scratch folder, one case per step of the data-file search (src/core/paths.h); make deb for the
# host and for rpi4, its control data, contents and maintainer scripts, unpacked and run.
EXTRA_TEST += $(B)/libusb-replay.so $(DEFAULT_CAPTURE)
SCRIPT_TESTS += tests/pkg/test_install.sh tests/pkg/test_deb.sh
# core/paths.c itself, compiled into the test with a scratch checkout, build and system
# configuration folder under $(B)/test-paths (the test makes them and copies itself into a
# scratch PREFIX/bin and into the scratch checkout to be run from each).
TESTS += test_paths
test_paths_SRCS := tests/pkg/test_paths.c
test_paths_DEPS := core
# (not under test-data: a sanitizer build links its test-data to the normal build's, and the
# install location is found from the binary's real path)
PATHS_TEST_DIR := $(abspath $(B))/test-paths
tests_pkg_CFLAGS += -DPATHS_TEST_DIR='"$(PATHS_TEST_DIR)"' -DAVB_CHECKOUT_DIR='"$(PATHS_TEST_DIR)/checkout"' \
    -DAVB_CHECKOUT_BUILD='"$(PATHS_TEST_DIR)/checkout/build"' -DAVB_SYSCONFDIR='"$(PATHS_TEST_DIR)/etc"'
