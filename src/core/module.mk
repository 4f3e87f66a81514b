# SPDX-License-Identifier: Apache-2.0
# core: arena, log, rings, fixed point, config, clock, signals. No dependencies but libc.
MODULES += core
core_SRCS := $(wildcard src/core/*.c)
core_DEPS :=
core_LDLIBS :=
