# SPDX-License-Identifier: Apache-2.0
# Build configurations: the kiosk build (board/host-kiosk) links only what runs on the box.
# test_kiosk_ldd.sh builds it (make BOARD=host-kiosk: the kiosk objects only, reused when up to date)
# and replays the default capture with it under the host build's shim.
EXTRA_TEST += $(B)/libusb-replay.so $(DEFAULT_CAPTURE)
SCRIPT_TESTS += tests/build/test_kiosk_ldd.sh
