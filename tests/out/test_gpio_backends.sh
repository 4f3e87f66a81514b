#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_gpio_backends.sh — the GPIO HAL with each of its compile-time backends (a build compiles
# one), with the tree's warnings as errors: gpio.c compiles with gpio_none.c (no AVB_GPIOD_MAJOR),
# with gpio_gpiod1.c against the system's libgpiod 1.x headers (skipped when pkg-config has no
# libgpiod 1.x) and with gpio_gpiod2.c against tests/out/gpiod2/gpiod.h, the libgpiod 2.x
# declarations. Then the one open / set / close sequence runs on each libgpiod backend
# (tests/out/test_gpio_seq.c) over simulated chips that stand in for the library
# (tests/out/gpiod_fake/), and the build's own object is checked to hold the backend pkg-config
# names. Needs the build's libcore.a (make test builds it first). Prints ok/not ok/skip lines.
cc=${CC:-cc}
flags="-std=c11 -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes -Werror -D_GNU_SOURCE -Isrc -Idrivers"
tmp=$(mktemp -d /tmp/avb_gpio_be.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
check() { # name, extra flags...
    name=$1; shift
    if $cc $flags "$@" -c -o "$tmp/$name.o" drivers/out/gpio.c >"$tmp/$name.log" 2>&1; then
        echo "ok - gpio_compiles_with_$name"
    else
        echo "not ok - gpio_compiles_with_$name"; sed 's/^/#   /' "$tmp/$name.log" | head -20
    fi
}
check none
major=$(pkg-config --modversion libgpiod 2>/dev/null | cut -d. -f1)
if [ "$major" = 1 ]; then check gpiod1 -DAVB_GPIOD_MAJOR=1
else echo "skip - gpio_compiles_with_gpiod1: pkg-config has no libgpiod 1.x (${major:-none})"; fi
check gpiod2 -DAVB_GPIOD_MAJOR=2 -Itests/out/gpiod2

# The sequence on each libgpiod backend, over the simulated chips (the 2.x backend scans a scratch
# folder of gpiochip* files instead of /dev).
core=${B:-build}/lib/libcore.a
fake=tests/out/gpiod_fake
mkdir -p "$tmp/dev" && : >"$tmp/dev/gpiochip0" && : >"$tmp/dev/gpiochip1" && : >"$tmp/dev/null"
run_seq() { # backend, extra flags...
    be=$1; shift
    if [ ! -f "$core" ]; then echo "not ok - gpio_sequence_on_$be: $core is missing (make test builds it)"; return; fi
    if $cc $flags "$@" -o "$tmp/seq_$be" tests/out/test_gpio_seq.c drivers/out/gpio.c "$fake/sim_chip.c" \
            "$fake/${be}_fake.c" "$core" -lm -pthread >"$tmp/seq_$be.log" 2>&1; then
        "$tmp/seq_$be" >"$tmp/seq_$be.out" 2>&1
        rc=$?
        sed -n "s/^\(ok\|not ok\|skip\) - /\1 - gpio_sequence_on_$be: /p" "$tmp/seq_$be.out"
        [ $rc -eq 0 ] || echo "not ok - gpio_sequence_on_$be: exited with status $rc"
    else
        echo "not ok - gpio_sequence_on_$be: does not build"; sed 's/^/#   /' "$tmp/seq_$be.log" | head -20
    fi
}
if [ "$major" = 1 ]; then run_seq gpiod1 -DAVB_GPIOD_MAJOR=1
else echo "skip - gpio_sequence_on_gpiod1: pkg-config has no libgpiod 1.x (${major:-none})"; fi
run_seq gpiod2 -DAVB_GPIOD_MAJOR=2 -Itests/out/gpiod2 -DGPIO_BE_DEV_DIR="\"$tmp/dev\""
# Each object's backend: its gpio_ops_gpiod name and the library calls it makes.
if [ -f "$tmp/gpiod2.o" ]; then
    if nm -u "$tmp/gpiod2.o" | grep -q ' gpiod_chip_request_lines$' && ! nm -u "$tmp/gpiod2.o" | grep -q ' gpiod_chip_open_by_label$'; then
        echo "ok - gpiod2_object_calls_the_2x_api"
    else
        echo "not ok - gpiod2_object_calls_the_2x_api"; nm -u "$tmp/gpiod2.o" | grep gpiod | sed 's/^/#   /'
    fi
fi
if [ -f "$tmp/none.o" ]; then
    if nm -u "$tmp/none.o" | grep -q ' gpiod_'; then
        echo "not ok - none_object_needs_no_libgpiod"; nm -u "$tmp/none.o" | grep gpiod | sed 's/^/#   /'
    else echo "ok - none_object_needs_no_libgpiod"; fi
fi
built=${B:-build}/obj/drivers/out/gpio.o
if [ -f "$built" ] && [ "$major" = 1 ]; then
    if nm -u "$built" | grep -q ' gpiod_chip_open_by_label$'; then echo "ok - build_object_is_the_gpiod1_backend"
    else echo "not ok - build_object_is_the_gpiod1_backend"; nm -u "$built" | grep gpiod | sed 's/^/#   /'; fi
fi
