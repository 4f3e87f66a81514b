# SPDX-License-Identifier: Apache-2.0
# Tests of the replay shim (drivers/replay): the shim linked directly into a test binary (module
# replay), trap captures from tests/replay/rp_gen.c.
tests_replay_CFLAGS += $(shell pkg-config --cflags libusb-1.0)
TESTS += test_replay_ctl test_replay_iso
test_replay_ctl_SRCS := tests/replay/test_replay_ctl.c tests/replay/rp_client.c tests/replay/rp_gen.c
test_replay_ctl_DEPS := replay
test_replay_iso_SRCS := tests/replay/test_replay_iso.c tests/replay/rp_client.c tests/replay/rp_gen.c \
    tests/support/alloc_count.c
test_replay_iso_DEPS := replay
# devices that leave and come back (hot-plug records), on cap_synth_hotplug_run captures
TESTS += test_replay_hotplug
test_replay_hotplug_SRCS := tests/replay/test_replay_hotplug.c tests/replay/rp_client.c tests/replay/rp_gen.c
test_replay_hotplug_DEPS := replay capsynth

# The libfreenect peer and the checker of its output, used by tests/replay/test_fn_peer.sh (and by
# the differential tests). fn_peer links Debian's libfreenect, never our code.
$(B)/tests/replay/fn_peer: tests/replay/fn_peer.c
	@mkdir -p $(@D)
	$(CC) -std=c11 $(OPT) -g $(CWARN) -D_GNU_SOURCE -o $@ $< -lfreenect
$(B)/tests/replay/rp_tool: $(B)/obj/tests/replay/rp_tool.o $(call libs_of,$(call deps_closure,capsynth))
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $< -Wl,--start-group $(call libs_of,$(call deps_closure,capsynth)) -Wl,--end-group $(LDLIBS)
$(B)/tests/replay/fn_sync_peer: tests/replay/fn_sync_peer.c
	@mkdir -p $(@D)
	$(CC) -std=c11 $(OPT) -g $(CWARN) -D_GNU_SOURCE -o $@ $< -lfreenect_sync -lfreenect
EXTRA_TEST += $(B)/tests/replay/fn_peer $(B)/tests/replay/rp_tool $(B)/tests/replay/fn_sync_peer
SCRIPT_TESTS += tests/replay/test_fn_peer.sh

# Our own driver (kinect over the libusb backend, linked against the real libusb-1.0) under the
# shim: the test re-executes itself with LD_PRELOAD=build/libusb-replay.so.
TESTS += test_kin_replay
test_kin_replay_SRCS := tests/replay/test_kin_replay.c
test_kin_replay_DEPS := kinect usb capsynth
$(B)/tests/test_kin_replay: $(B)/libusb-replay.so

BENCHES += bench_replay
bench_replay_SRCS := tests/replay/bench_replay.c
bench_replay_DEPS := replay capsynth
