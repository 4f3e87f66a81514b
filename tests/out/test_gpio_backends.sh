#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# test_gpio_backends.sh — the GPIO HAL compiles with each of its compile-time backends, with the
# tree's warnings as errors: gpio.c with gpio_none.c (no AVB_GPIOD_MAJOR), with gpio_gpiod1.c
# against the system's libgpiod 1.x headers (skipped when pkg-config has no libgpiod 1.x), and
# with gpio_gpiod2.c against tests/out/gpiod2/gpiod.h, the libgpiod 2.x declarations (this machine
# builds one backend, so the other two are only compiled here). Also checks that the build's own
# object holds the backend pkg-config names. Prints ok/not ok/skip lines.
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
