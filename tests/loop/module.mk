# SPDX-License-Identifier: Apache-2.0
# The appliance loop as a whole (tests/loop/): zero heap allocations in the steady state.
TESTS += test_loop_alloc
test_loop_alloc_SRCS := tests/loop/test_loop_alloc.c tests/support/alloc_count.c
test_loop_alloc_DEPS := app
# Written to a temporary name and renamed: a reader that has the old file mapped keeps it intact.
$(B)/test-data/loop-310.pcap: $(B)/default-scene/INDEX.txt | $(B)/avatarbox
	@mkdir -p $(@D)
	$(B)/avatarbox synth --force $@.tmp --depth $(B)/default-scene --rgb $(B)/default-scene --frames 310 --faults /dev/null
	mv $@.tmp $@
EXTRA_TEST += $(B)/test-data/loop-310.pcap $(B)/libusb-replay.so

# Four people (the default photograph in a 2x2 grid): the loop tracks 4 faces with no allocation.
$(B)/test-data/scene4/INDEX.txt: $(B)/default-scene/INDEX.txt | $(B)/avb-mkscene $(SCENE_INPUTS)
	@mkdir -p $(@D)
	$(B)/avb-mkscene $(B)/default-scene/astronaut.png $(@D) --frames 30 --grid 4
$(B)/test-data/loop4-150.pcap: $(B)/test-data/scene4/INDEX.txt | $(B)/avatarbox
	$(B)/avatarbox synth --force $@.tmp --depth $(B)/test-data/scene4 --rgb $(B)/test-data/scene4 --frames 150 --faults /dev/null
	mv $@.tmp $@
EXTRA_TEST += $(B)/test-data/loop4-150.pcap
TESTS += test_loop_alloc4
test_loop_alloc4_SRCS := tests/loop/test_loop_alloc4.c tests/support/alloc_count.c
test_loop_alloc4_DEPS := app

# The Kinect leaving and coming back 6 times: the loop reconnects with no allocation.
$(B)/test-data/hotplug-6x.pcap: $(B)/default-scene/INDEX.txt | $(B)/avatarbox
	@mkdir -p $(@D)
	$(B)/avatarbox synth --force $@.tmp --depth $(B)/default-scene --rgb $(B)/default-scene --frames 70 --hotplug 6 --hotplug-gap 150 --faults /dev/null
	mv $@.tmp $@
EXTRA_TEST += $(B)/test-data/hotplug-6x.pcap
TESTS += test_loop_hotplug
test_loop_hotplug_SRCS := tests/loop/test_loop_hotplug.c tests/support/alloc_count.c
test_loop_hotplug_DEPS := app
