# SPDX-License-Identifier: Apache-2.0
# Benchmarks of the Kinect layer (make bench): ours vs libfreenect over the same shim and capture.
BENCH_TOOLS += bench_decode
bench_decode_SRCS := tests/bench/bench_decode.c
bench_decode_DEPS := app
$(B)/bench/bench_fn: tests/bench/bench_fn.c
	@mkdir -p $(@D)
	$(CC) -std=c11 $(OPT) -g $(CWARN) -D_GNU_SOURCE -o $@ $< -lfreenect
EXTRA_BENCH += $(B)/bench/bench_fn $(B)/test-data/loop-310.pcap $(B)/libusb-replay.so
# bench_report.sh runs bench_decode.sh and writes docs/performance.md
# The loop as it runs (make bench: tests/bench/bench_report.sh -> docs/performance.md): every stage
# timed on the processing thread through link-time wrappers, no change to the stages.
BENCH_TOOLS += bench_loop
bench_loop_SRCS := tests/bench/bench_loop.c
bench_loop_DEPS := app
bench_loop_LDLIBS := -Wl,--wrap=pre_depth_frame,--wrap=pre_video_frame,--wrap=faces_frame,--wrap=lm_fit_fixed,--wrap=pose_estimate,--wrap=blend_eval_faces
EXTRA_BENCH += $(B)/default-capture.pcap $(B)/test-data/loop4-150.pcap $(B)/tools/lm_oracle
BENCH_SCRIPTS += tests/bench/bench_report.sh
