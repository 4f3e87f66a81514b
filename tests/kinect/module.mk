# SPDX-License-Identifier: Apache-2.0
# Kinect driver tests: pure parts (stream, unpack, reg) and the device over the fake USB backend
# (tests/kinect/fake_usb.c implements drivers/usb/usb.h; the libusb backend is not linked).
TESTS += test_kin_stream test_kin_unpack test_kin_reg test_kin_cmd test_kin_dev test_usb_libusb
test_kin_stream_SRCS := tests/kinect/test_kin_stream.c
test_kin_stream_DEPS := kinect core
TESTS += test_kin_stream_u16
test_kin_stream_u16_SRCS := tests/kinect/test_kin_stream_u16.c
test_kin_stream_u16_DEPS := kinect core
test_kin_unpack_SRCS := tests/kinect/test_kin_unpack.c
test_kin_unpack_DEPS := kinect core
test_kin_reg_SRCS := tests/kinect/test_kin_reg.c
test_kin_reg_DEPS := kinect core
test_kin_cmd_SRCS := tests/kinect/test_kin_cmd.c tests/kinect/fake_usb.c
test_kin_cmd_DEPS := kinect core
test_kin_dev_SRCS := tests/kinect/test_kin_dev.c tests/kinect/fake_usb.c
test_kin_dev_DEPS := kinect core
test_usb_libusb_SRCS := tests/kinect/test_usb_libusb.c
test_usb_libusb_DEPS := usb core
# counts allocations to prove the packet/frame path allocates nothing
test_kin_dev_LDLIBS := -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc
BENCHES += bench_kinect
bench_kinect_SRCS := tests/kinect/bench_kinect.c
bench_kinect_DEPS := kinect core
# the tap of the libusb backend, over the replay shim (re-executes itself with LD_PRELOAD)
TESTS += test_usb_tap
test_usb_tap_SRCS := tests/kinect/test_usb_tap.c
test_usb_tap_DEPS := kinect usb capsynth
$(B)/tests/test_usb_tap: $(B)/libusb-replay.so
# Differential test against Debian's libfreenect over the replay shim (fn_peer is the replay
# module's peer); kin_dump is our side.
$(B)/tests/kinect/kin_dump: $(B)/obj/tests/kinect/kin_dump.o $(B)/lib/libkinect.a $(B)/lib/libusb.a $(B)/lib/libcore.a
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ $(usb_LDLIBS) $(LDLIBS)
EXTRA_TEST += $(B)/tests/kinect/kin_dump
SCRIPT_TESTS += tests/kinect/test_kin_lfdiff.sh
TESTS += test_kin_pool
test_kin_pool_SRCS := tests/kinect/test_kin_pool.c tests/kinect/fake_usb.c
test_kin_pool_DEPS := kinect core
TESTS += test_kin_threads
test_kin_threads_SRCS := tests/kinect/test_kin_threads.c
test_kin_threads_DEPS := kinect usb capsynth
$(B)/tests/test_kin_threads: $(B)/libusb-replay.so
TESTS += test_kin_faults
test_kin_faults_SRCS := tests/kinect/test_kin_faults.c
test_kin_faults_DEPS := kinect usb capsynth
$(B)/tests/test_kin_faults: $(B)/libusb-replay.so
# USB failures of a kiosk over the fake backend: busy interface, usbfs ENOMEM, failed resubmits
TESTS += test_kin_errors
test_kin_errors_SRCS := tests/kinect/test_kin_errors.c tests/kinect/fake_usb.c
test_kin_errors_DEPS := kinect core

# the one-pass decoders against the step-by-step reference (tests/simd builds it again with -mavx2)
TESTS += test_kin_decode
test_kin_decode_SRCS := tests/kinect/test_kin_decode.c
test_kin_decode_DEPS := kinect capsynth core
