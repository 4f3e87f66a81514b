# SPDX-License-Identifier: Apache-2.0
# Installation and packages (pkg/module.mk, docs/install.md): a staged make install run from / and a
# scratch folder, one case per step of the data-file search (src/core/paths.h); make deb for the
# host and for rpi4, its control data, contents and maintainer scripts, unpacked and run.
EXTRA_TEST += $(B)/libusb-replay.so $(DEFAULT_CAPTURE)
SCRIPT_TESTS += tests/pkg/test_install.sh tests/pkg/test_deb.sh
