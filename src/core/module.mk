# SPDX-License-Identifier: Apache-2.0
# core: arena, log, rings, fixed point, config, clock, signals. No dependencies but libc.
MODULES += core
core_SRCS := $(wildcard src/core/*.c)
core_DEPS :=
core_LDLIBS :=
# paths.c (core/paths.h) has the build's own checkout and the system configuration folder compiled
# in; a stamp that changes only with their values rebuilds it when one changes.
SYSCONFDIR ?= /etc
PATHS_DEFS := -DAVB_CHECKOUT_DIR='"$(abspath .)"' -DAVB_CHECKOUT_BUILD='"$(abspath $(HOST_B))"' \
    -DAVB_SYSCONFDIR='"$(SYSCONFDIR)"'
$(B)/obj/src/core/paths.o: CPPFLAGS += $(PATHS_DEFS)
$(B)/obj/src/core/paths.o: $(B)/obj/src/core/paths.defs
$(B)/obj/src/core/paths.defs: FORCE
	@mkdir -p $(@D)
	@echo '$(abspath .) $(abspath $(HOST_B)) $(SYSCONFDIR)' | cmp -s - $@ || \
	    echo '$(abspath .) $(abspath $(HOST_B)) $(SYSCONFDIR)' >$@
.PHONY: FORCE
FORCE:
