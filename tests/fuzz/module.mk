# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets (clang -fsanitize=fuzzer,address,undefined) for the parsers that take outside
# input: the isochronous packet state machine, the pcap reader, the config parser and the model
# loaders (landmarks, detector, blendshape basis). Seeds: tests/fuzz/corpus/NAME/ (small synthetic
# files). `make test` runs each briefly over its seeds (tests/fuzz/test_fuzz.sh, FUZZ_SECONDS, 2 s
# by default); `make fuzz` runs each for FUZZ_SECONDS (default 600) with a working corpus in
# $(B)/fuzz/corpus-NAME, crashes in $(B)/fuzz/crash-NAME-*.
FUZZ_CC ?= clang
FUZZ_B := $(B)/fuzz
FUZZ_FLAGS := -std=c11 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
    -fno-omit-frame-pointer -Isrc -Idrivers -Iboard/$(BOARD) -D_GNU_SOURCE -pthread -Wall
FUZZERS := kin_stream cap_pcap config lm_model det_model blend_basis proto_dec
fuzz_kin_stream_SRCS := drivers/kinect/kin_stream.c drivers/kinect/kin_modes.c src/core/log.c
fuzz_cap_pcap_SRCS := drivers/capture/cap_pcap.c src/core/log.c
fuzz_config_SRCS := src/core/config.c src/core/log.c
fuzz_lm_model_SRCS := src/landmarks/lm_model.c src/landmarks/lm_fit_fixed.c src/landmarks/lm_fit_float.c \
    src/core/crc32.c src/core/arena.c src/core/log.c src/core/fixed.c
fuzz_det_model_SRCS := $(wildcard src/detect/*.c) src/core/crc32.c src/core/arena.c src/core/arena_file.c src/core/log.c src/core/fixed.c
fuzz_proto_dec_SRCS := src/out/proto_dec.c src/out/proto_cobs.c src/out/proto_enc.c
fuzz_blend_basis_SRCS := src/blend/blend_basis.c src/core/crc32.c src/core/log.c src/core/arena.c src/core/arena_file.c
FUZZ_BINS = $(addprefix $(FUZZ_B)/fuzz_,$(FUZZERS))

define FUZZ_RULE
$(FUZZ_B)/fuzz_$(1): tests/fuzz/fuzz_$(1).c tests/fuzz/fuzz_common.h $(fuzz_$(1)_SRCS)
	@mkdir -p $$(@D)
	$(FUZZ_CC) $(FUZZ_FLAGS) -o $$@ tests/fuzz/fuzz_$(1).c $(fuzz_$(1)_SRCS) -lm
endef
$(foreach f,$(FUZZERS),$(eval $(call FUZZ_RULE,$(f))))
$(FUZZ_B)/fuzz_config: tests/support/cfg_schema.h

# The image and video input is C++ over OpenCV (host only): clang++, OpenCV's flags, and the C log
# compiled as C beside it. OpenCV itself is not instrumented; our checks and the exception wall are.
FUZZ_CXX ?= clang++
FUZZ_CXXFLAGS := $(filter-out -std=c11,$(FUZZ_FLAGS)) -std=c++17
ifneq ($(shell pkg-config --exists opencv4 2>/dev/null && echo y),)
FUZZERS += input
$(FUZZ_B)/fuzz_log.o: src/core/log.c
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_FLAGS) -c -o $@ $<
$(FUZZ_B)/fuzz_input: tests/fuzz/fuzz_input.cpp tests/fuzz/fuzz_common.h src/host/input/input.cpp src/host/input/input.h $(FUZZ_B)/fuzz_log.o
	@mkdir -p $(@D)
	$(FUZZ_CXX) $(FUZZ_CXXFLAGS) -Isrc/host $(shell pkg-config --cflags opencv4) -o $@ tests/fuzz/fuzz_input.cpp \
	    src/host/input/input.cpp $(FUZZ_B)/fuzz_log.o $(shell pkg-config --libs opencv4) -lm
endif

# Built for `make test` when clang is there (config/packages.debian lists it under test); the
# script skips with a message otherwise.
ifneq ($(shell command -v $(FUZZ_CC) 2>/dev/null),)
EXTRA_TEST += $(FUZZ_BINS)
endif
SCRIPT_TESTS += tests/fuzz/test_fuzz.sh

.PHONY: fuzz
fuzz: deps-test $(FUZZ_BINS)
	@B=$(B) FUZZ_SECONDS=$${FUZZ_SECONDS:-600} FUZZ_LONG=1 tests/fuzz/test_fuzz.sh $(FUZZERS)

# The synthetic seeds of the model loaders (committed; regenerate after a format change).
.PHONY: fuzz-seeds
fuzz-seeds: $(B)/cascade_convert
	@mkdir -p $(FUZZ_B)
	$(CC) -std=c11 -g $(CPPFLAGS) -o $(FUZZ_B)/mkseeds tests/fuzz/mkseeds.c src/landmarks/lm_blob_write.c \
	    src/landmarks/lm_model.c src/landmarks/lm_fit_fixed.c src/landmarks/lm_fit_float.c src/core/fixed.c \
	    src/blend/blend_basis.c src/core/crc32.c src/core/log.c src/core/arena.c src/core/arena_file.c src/core/progress.c \
	    src/out/proto_enc.c src/out/proto_cobs.c -lm
	@mkdir -p tests/fuzz/corpus/proto_dec tests/fuzz/corpus/input
	$(FUZZ_B)/mkseeds tests/fuzz/corpus
	$(CXX) -std=c++17 -O1 $(shell pkg-config --cflags opencv4) -o $(FUZZ_B)/mkseeds_input tests/fuzz/mkseeds_input.cpp \
	    $(shell pkg-config --libs opencv4)
	$(FUZZ_B)/mkseeds_input tests/fuzz/corpus/input
	$(B)/cascade_convert tests/fuzz/tiny_haar.xml tests/fuzz/corpus/det_model/tiny_haar.bin
