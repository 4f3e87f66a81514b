# SPDX-License-Identifier: Apache-2.0
# Capture tests: pcap reader/writer (capture), synthesiser (capsynth, src/host/capture), frame files, the `avatarbox synth` command.
TESTS += test_cap_pcap
test_cap_pcap_SRCS := tests/capture/test_cap_pcap.c
test_cap_pcap_DEPS := capture core
TESTS += test_cap_synth
test_cap_synth_SRCS := tests/capture/test_cap_synth.c
test_cap_synth_DEPS := capsynth
TESTS += test_cap_frames
test_cap_frames_SRCS := tests/capture/test_cap_frames.c
test_cap_frames_DEPS := capsynth
SCRIPT_TESTS += tests/capture/test_synth_cli.sh
BENCHES += bench_cap
bench_cap_SRCS := tests/capture/bench_cap.c
bench_cap_DEPS := capsynth
