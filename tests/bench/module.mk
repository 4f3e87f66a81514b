# Benchmarks of the Kinect layer (make bench): ours vs libfreenect over the same shim and capture.
BENCH_TOOLS += bench_decode
bench_decode_SRCS := tests/bench/bench_decode.c
bench_decode_DEPS := app
$(B)/bench/bench_fn: tests/bench/bench_fn.c
	@mkdir -p $(@D)
	$(CC) -std=c11 $(OPT) -g $(CWARN) -D_GNU_SOURCE -o $@ $< -lfreenect
EXTRA_BENCH += $(B)/bench/bench_fn $(B)/test-data/loop-310.pcap $(B)/libusb-replay.so
BENCH_SCRIPTS += tests/bench/bench_decode.sh
