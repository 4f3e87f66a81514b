# SPDX-License-Identifier: Apache-2.0
# Unit tests of the core. Each test_*.c is one binary; modules it links come from its line here.
TESTS += test_core_arena
test_core_arena_SRCS := tests/unit/test_core_arena.c
test_core_arena_DEPS := core

TESTS += test_core_fixed
test_core_fixed_SRCS := tests/unit/test_core_fixed.c
test_core_fixed_DEPS := core

# The allocator interposer: any test that must prove "no allocation" lists it in its SRCS.
tests_support_CFLAGS += -fno-builtin-malloc -fno-builtin-calloc -fno-builtin-realloc -fno-builtin-free
TESTS += test_alloc_count
test_alloc_count_SRCS := tests/unit/test_alloc_count.c tests/support/alloc_count.c
test_alloc_count_DEPS :=

TESTS += test_core_config
test_core_config_SRCS := tests/unit/test_core_config.c tests/support/alloc_count.c
test_core_config_DEPS := core

# The avatarbox settings and `avatarbox config` (module settings alone: build/avatarbox may be
# broken by another module while this still has to be checked).
TESTS += test_app_settings
test_app_settings_SRCS := tests/unit/test_app_settings.c
test_app_settings_DEPS := settings

TESTS += test_core_sig
test_core_sig_SRCS := tests/unit/test_core_sig.c
test_core_sig_DEPS := core

TESTS += test_core_rt
test_core_rt_SRCS := tests/unit/test_core_rt.c
test_core_rt_DEPS := core

BENCHES += bench_core
bench_core_SRCS := tests/unit/bench_core.c
bench_core_DEPS := core

TESTS += test_core_cli
test_core_cli_SRCS := tests/unit/test_core_cli.c
test_core_cli_DEPS := core

TESTS += test_core_crc32
test_core_crc32_SRCS := tests/unit/test_core_crc32.c
test_core_crc32_DEPS := core

TESTS += test_csv_sink
test_csv_sink_SRCS := tests/unit/test_csv_sink.c tests/support/alloc_count.c
test_csv_sink_DEPS := app core
