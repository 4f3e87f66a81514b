# replay: build/libusb-replay.so, a libusb-1.0 that answers from a usbmon capture (docs/replay.md).
# The libusb API objects go straight into the .so (static archives would not be pulled in), with
# the only other sources it needs (the pcap reader, log, arena), so a half-edited capture or core
# module never stops the shim from building; the version script exports libusb_* only.
REPLAY_SRCS := $(wildcard drivers/replay/*.c) drivers/capture/cap_pcap.c src/core/log.c src/core/arena.c
drivers_replay_CFLAGS += $(shell pkg-config --cflags libusb-1.0)
SHLIBS += libusb-replay
libusb-replay_SRCS := $(REPLAY_SRCS)
libusb-replay_MODS :=
libusb-replay_LDLIBS := -Wl,--version-script=drivers/replay/exports.map -Wl,-z,defs
$(B)/libusb-replay.so: drivers/replay/exports.map

# Tests: the shim linked directly into a test binary, trap captures from tests/replay/rp_gen.c.
TESTS += test_replay_ctl test_replay_iso
test_replay_ctl_SRCS := tests/replay/test_replay_ctl.c tests/replay/rp_client.c tests/replay/rp_gen.c $(REPLAY_SRCS)
test_replay_ctl_MODS :=
test_replay_iso_SRCS := tests/replay/test_replay_iso.c tests/replay/rp_client.c tests/replay/rp_gen.c \
    tests/support/alloc_count.c $(REPLAY_SRCS)
test_replay_iso_MODS :=
tests_replay_CFLAGS += $(shell pkg-config --cflags libusb-1.0)

# The libfreenect peer and the checker of its output, used by tests/replay/test_fn_peer.sh (and by
# the differential tests in tests/diff). fn_peer links Debian's libfreenect, never our code.
$(B)/tests/replay/fn_peer: tests/replay/fn_peer.c
	@mkdir -p $(@D)
	$(CC) -std=c11 $(OPT) -g $(CWARN) -D_GNU_SOURCE -o $@ $< -lfreenect
$(B)/tests/replay/rp_tool: $(B)/obj/tests/replay/rp_tool.o $(B)/lib/libcapture.a $(B)/lib/libcore.a
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ $(LDLIBS)
$(B)/tests/replay/fn_sync_peer: tests/replay/fn_sync_peer.c
	@mkdir -p $(@D)
	$(CC) -std=c11 $(OPT) -g $(CWARN) -D_GNU_SOURCE -o $@ $< -lfreenect_sync -lfreenect
EXTRA_TEST += $(B)/tests/replay/fn_peer $(B)/tests/replay/rp_tool $(B)/tests/replay/fn_sync_peer
SCRIPT_TESTS += tests/replay/test_fn_peer.sh

# Our own driver (kinect over the libusb backend, linked against the real libusb-1.0) under the
# shim: the test re-executes itself with LD_PRELOAD=build/libusb-replay.so.
TESTS += test_kin_replay
test_kin_replay_SRCS := tests/replay/test_kin_replay.c
test_kin_replay_MODS := kinect usb capture core
$(B)/tests/test_kin_replay: $(B)/libusb-replay.so

BENCHES += bench_replay
bench_replay_SRCS := tests/replay/bench_replay.c $(REPLAY_SRCS)
bench_replay_MODS := capture core
