# SPDX-License-Identifier: Apache-2.0
# avatarbox — top-level build.
#
# Targets: all (default), test, run, bench, soak, deps, clean, install, uninstall, deb (pkg/module.mk).
# Every folder with code has a module.mk that declares, with the helpers below:
#   MODULES += name        name_SRCS (C/C++ files of its own folder), name_DEPS (the modules it uses
#                          directly), name_LDLIBS (system libraries it needs)
#   PROGS   += name        a program in build/: name_SRCS, name_DEPS, name_LDLIBS
#   SHLIBS  += name        a shared object build/name.so: name_SRCS, name_DEPS, name_LDLIBS
#   TESTS   += name        a unit-test binary build/tests/name: name_SRCS, name_DEPS, name_LDLIBS
#   SCRIPT_TESTS += path   a shell test run by tests/run.sh (prints ok/not ok/skip lines like the binaries)
#   BENCHES += name        a benchmark binary build/bench/name (run by `make bench`, no arguments)
#   BENCH_TOOLS += name    built like BENCHES but only run by a BENCH_SCRIPTS script; EXTRA_BENCH: other inputs
# Modules are static archives (build/lib/libNAME.a) so a broken module never stops the others from
# building. A module lists its direct dependencies once (name_DEPS); a program, shared object, test
# or benchmark links the closure of the modules it names (deps_closure below).
#
# Boards (board/NAME/board.mk, make BOARD=NAME): linux-pc (the default) is the host build: every
# command and tool, the tests and benchmarks. A board that sets KIOSK := 1 (host-kiosk, rpi4) is the
# appliance as it ships: only the modules under src/ and drivers/ outside src/host/, only the kiosk
# commands (src/app/commands.def), its own build directory, and the inputs made by host tools (the
# canonical face table; at run time the models and the basis) taken from the host build in $(HOST_B).

.DEFAULT_GOAL := all
BOARD    ?= linux-pc
-include board/$(BOARD)/board.mk
# pkg-config for the board's target: make 4.3 does not pass exported variables to $(shell), so a
# cross board's PKG_CONFIG_LIBDIR is given on the command line of every query.
PKG_CONFIG := $(if $(PKG_CONFIG_LIBDIR),PKG_CONFIG_LIBDIR=$(PKG_CONFIG_LIBDIR) pkg-config,pkg-config)
B        ?= build
HOST_B   ?= build
HOST_BOARD ?= linux-pc
CC       ?= gcc
CXX      ?= g++
OPT      ?= -O2
CPPFLAGS += -Isrc -Idrivers -Iboard/$(BOARD) -D_GNU_SOURCE -MMD -MP
# Host-only code (src/host/) keeps the include paths of the module it completes (capture/...,
# preview/...); a kiosk build has no such path, so kiosk code that includes a host header fails to compile.
ifeq ($(KIOSK),1)
CPPFLAGS += -DAVB_KIOSK=1
else
CPPFLAGS += -Isrc/host
endif
CWARN    := -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes -Werror
CFLAGS   += -std=c11 $(OPT) -g -fPIC $(CWARN) -pthread
CXXFLAGS += -std=c++17 $(OPT) -g -fPIC -Wall -Wextra -Werror -pthread
LDFLAGS  += -pthread
LDLIBS   += -lm

MODULES :=
PROGS :=
SHLIBS :=
TESTS :=
SCRIPT_TESTS :=
BENCHES :=
BENCH_TOOLS :=

ifeq ($(KIOSK),1)
include $(sort $(wildcard src/*/module.mk drivers/*/module.mk))
else
include $(sort $(wildcard src/*/module.mk src/host/*/module.mk drivers/*/module.mk tests/*/module.mk))
endif
# make install / uninstall / deb (PREFIX, DESTDIR; docs/install.md), for every board
include pkg/module.mk

# deps_closure LIST: the modules of LIST and every module reachable from them through NAME_DEPS,
# each once. The set grows by one step of DEPS until it stops changing (cycles end too); it is
# sorted, which is safe because every link puts the archives inside --start-group/--end-group.
deps_step = $(sort $(1) $(foreach m,$(1),$($(m)_DEPS)))
deps_closure = $(if $(filter-out $(sort $(1)),$(call deps_step,$(1))),$(call deps_closure,$(call deps_step,$(1))),$(sort $(1)))
# The modules a program (shared object, test, benchmark) links, after checking that each exists in
# this build: in a kiosk build a missing one is a host-only module that kiosk code must not use.
mods_of = $(call check_mods,$(1),$(call deps_closure,$($(1)_DEPS)))
check_mods = $(if $(filter-out $(MODULES),$(2)),$(error $(1) needs module(s) $(filter-out $(MODULES),$(2)) \
    ($(strip $(foreach m,$(filter-out $(MODULES),$(2)),$(m) via $(strip $(foreach d,$(1) $(call deps_closure,$($(1)_DEPS)),$(if $(filter $(m),$($(d)_DEPS)),$(d))))))), \
    not part of this build$(if $(filter 1,$(KIOSK)), (board $(BOARD) is a kiosk build: src/host/ is left out))),$(2))

objs_of = $(patsubst %.c,$(B)/obj/%.o,$(filter %.c,$(1))) $(patsubst %.cpp,$(B)/obj/%.o,$(filter %.cpp,$(1)))
libs_of = $(foreach m,$(1),$(B)/lib/lib$(m).a)
ldlibs_of = $(foreach m,$(1),$($(m)_LDLIBS))
# C++ objects need the C++ driver at link time.
linker_for = $(if $(filter %.cpp,$(1) $(foreach m,$(2),$($(m)_SRCS))),$(CXX),$(CC))

define MODULE_RULES
$(B)/lib/lib$(1).a: $(call objs_of,$($(1)_SRCS))
	@mkdir -p $$(@D)
	@rm -f $$@
	ar rcs $$@ $$^
endef

# $(1) name, $(2) directory, $(3) suffix, $(4) extra link flags, $(5) the closure of its modules.
define LINK_RULES
$(2)/$(1)$(3): $(call objs_of,$($(1)_SRCS)) $(call libs_of,$(5))
	@mkdir -p $$(@D)
	$(call linker_for,$($(1)_SRCS),$(5)) $(LDFLAGS) $(4) -o $$@ $(call objs_of,$($(1)_SRCS)) \
	    -Wl,--start-group $(call libs_of,$(5)) -Wl,--end-group \
	    $($(1)_LDLIBS) $(call ldlibs_of,$(5)) $(LDLIBS)
endef
link_rules = $(eval $(call LINK_RULES,$(1),$(2),$(3),$(4),$(call mods_of,$(1))))

$(foreach m,$(MODULES),$(eval $(call MODULE_RULES,$(m))))
$(foreach p,$(PROGS),$(call link_rules,$(p),$(B),,))
$(foreach p,$(SHLIBS),$(call link_rules,$(p),$(B),.so,-shared))
$(foreach p,$(TESTS),$(call link_rules,$(p),$(B)/tests,,))
$(foreach p,$(BENCHES) $(BENCH_TOOLS),$(call link_rules,$(p),$(B)/bench,,))

# A kiosk build makes its programs only (the replay shim, a test tool, stays a target of its own).
ifeq ($(KIOSK),1)
PROG_BINS  := $(addprefix $(B)/,$(PROGS))
else
PROG_BINS  := $(addprefix $(B)/,$(PROGS)) $(addprefix $(B)/,$(addsuffix .so,$(SHLIBS)))
endif
TEST_BINS  := $(addprefix $(B)/tests/,$(TESTS))
BENCH_BINS := $(addprefix $(B)/bench/,$(BENCHES))
BENCH_TOOL_BINS := $(addprefix $(B)/bench/,$(BENCH_TOOLS))

$(B)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) $($(subst /,_,$(dir $<))CFLAGS) -c -o $@ $<

$(B)/obj/%.o: %.cpp
	@mkdir -p $(@D)
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) $($(subst /,_,$(dir $<))CXXFLAGS) -c -o $@ $<

.PHONY: all test run run-after bench soak deps deps-build deps-test clean tests-build
# Stages that render something after the loop (preview video, overlays) hook in with RUN_AFTER.
run-after: $(RUN_AFTER)
all: deps-build $(PROG_BINS) $(EXTRA_ALL)

# Debian/npm packages: installed when missing, with a line per step while they install (the
# packages by name, download and set-up progress, the time), a quick silent no-op when present
# (see src/tools/ensure-deps.sh). `make deps` installs what `make test` needs.
deps: deps-test
deps-build:
	@src/tools/ensure-deps.sh build
deps-test:
	@src/tools/ensure-deps.sh test

tests-build: $(PROG_BINS) $(TEST_BINS) $(EXTRA_ALL) $(EXTRA_TEST)

# The main job on the embedded default: the replay of build/default-capture.pcap (made from Debian
# inputs by src/host/scene/module.mk) through the appliance loop. RUN_ARGS passes options to `avatarbox run`.
run: deps-build
	@$(MAKE) --no-print-directory all
	$(B)/avatarbox run --overlay $(B)/overlay.png --au-csv $(B)/run-au.csv $(RUN_ARGS)
	@$(MAKE) --no-print-directory run-after

test: deps-test
	@$(MAKE) --no-print-directory tests-build
	@tests/run.sh $(TEST_BINS) $(SCRIPT_TESTS)

bench: deps-test
	@$(MAKE) --no-print-directory $(PROG_BINS) $(BENCH_BINS) $(BENCH_TOOL_BINS) $(EXTRA_ALL) $(EXTRA_TEST) $(EXTRA_BENCH)
	@set -e; for b in $(BENCH_BINS); do echo "== $$b"; $$b; done; \
	for s in $(BENCH_SCRIPTS); do echo "== $$s"; $$s; done

clean:
	rm -rf $(B)

-include $(shell find $(B)/obj -name '*.d' 2>/dev/null)
