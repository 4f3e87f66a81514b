# SPDX-License-Identifier: Apache-2.0
# Output tests (tests/out/): the protocol (vectors of docs/protocol.md, faults), the portable
# decoder built freestanding, the outputs in the running appliance (GPIO fake, UDP, a pty line,
# zero allocations), the serial line end to end over socat ptys with a fault-injecting relay, VMC
# into liblo's oscdump, the real GPIO backend on gpio-sim where the kernel has it, the GPIO HAL
# compiled with each of its backends and its open / set / close sequence run on both libgpiod ones
# over simulated chips (test_gpio_backends.sh: test_gpio_seq.c, gpiod_fake/; libgpiod 2.x against
# the declarations in gpiod2/gpiod.h), and the bench of a display that stops reading.
tests_out_CFLAGS += -Itests
TESTS += test_proto test_proto_portable test_out_loop test_gpio_sim
test_proto_SRCS := tests/out/test_proto.c
test_proto_DEPS := out
# The decoder as a controller compiles it: C99, freestanding, pedantic, no libc (checked with nm by
# test_out_serial.sh); the test itself is hosted.
tests_out_portable_CFLAGS += -std=c99 -ffreestanding -fno-builtin -pedantic
test_proto_portable_SRCS := tests/out/test_proto_portable.c tests/out/portable/proto_portable.c
test_proto_portable_DEPS := core
test_out_loop_SRCS := tests/out/test_out_loop.c tests/support/alloc_count.c
test_out_loop_DEPS := app
test_gpio_sim_SRCS := tests/out/test_gpio_sim.c
test_gpio_sim_DEPS := outdrv
BENCH_TOOLS += fault_relay stall_reader
fault_relay_SRCS := tests/out/fault_relay.c
fault_relay_DEPS := out
stall_reader_SRCS := tests/out/stall_reader.c
stall_reader_DEPS := out
SCRIPT_TESTS += tests/out/test_out_serial.sh tests/out/test_vmc_oscdump.sh tests/out/test_gpio_backends.sh
BENCH_SCRIPTS += tests/out/bench_out_stall.sh
EXTRA_TEST += $(B)/bench/fault_relay $(B)/bench/stall_reader
