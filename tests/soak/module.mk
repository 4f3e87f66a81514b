# SPDX-License-Identifier: Apache-2.0
# make soak: the appliance loop on 108,000 depth frames (one hour at 30 fps) replayed as fast as
# it takes them, looping over a 300-frame capture with injected packet faults (tests/soak/soak.c).
# Not part of make test. SOAK_FRAMES=N for a shorter run; the report goes to $(B)/soak-report.txt
# and, as its own section, to docs/performance.md (tests/soak/soak_report.sh).
$(B)/test-data/soak-300.pcap: $(B)/default-scene/INDEX.txt | $(B)/avatarbox
	@mkdir -p $(@D)
	$(B)/avatarbox synth --force $@.tmp --depth $(B)/default-scene --rgb $(B)/default-scene --frames 300 \
	    --loss 0.0003 --bad-magic 12 --truncate 12 --seq-jump 6 --seed 7 --faults $@.faults
	mv $@.tmp $@
BENCH_TOOLS += soak
soak_SRCS := tests/soak/soak.c tests/support/alloc_count.c
soak_DEPS := app

.PHONY: soak
soak: deps-test
	@$(MAKE) --no-print-directory all $(B)/bench/soak $(B)/test-data/soak-300.pcap $(B)/libusb-replay.so
	@$(B)/bench/soak | tee $(B)/soak-report.txt
	@tests/soak/soak_report.sh $(B)/soak-report.txt docs/performance.md
