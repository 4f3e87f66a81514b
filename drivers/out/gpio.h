/* SPDX-License-Identifier: Apache-2.0 */
/* gpio.h — a small GPIO output HAL: a few named lines on a chip found by its label.
 *
 *   const char *names[] = { "GPIO17", "GPIO27", "GPIO22" };
 *   struct gpio_out *g; gpio_open(gpio_backend_for("pinctrl-bcm2711"), "pinctrl-bcm2711", names, 3,
 *                                 "avatarbox", &g);                         (init; may allocate)
 *   gpio_set(g, 1, 1);                                                     (any time; no allocation)
 *   gpio_close(g);
 *
 * Backends: the libgpiod one chosen at build time from `pkg-config --modversion libgpiod`, which
 * gpio.c includes and runs its one open / set / close sequence on (gpio_gpiod1.c for 1.6:
 * gpiod_chip_open_by_label, gpiod_chip_find_line, gpiod_line_request_output; gpio_gpiod2.c for
 * 2.x: the chip whose gpiod_chip_info label matches among /dev/gpiochip*,
 * gpiod_chip_get_line_offset_from_name, one gpiod_line_request for all lines; gpio_none.c when
 * libgpiod is absent: -ENOSYS), and an in-memory fake (chip "fake") that records every level change
 * with its CLOCK_MONOTONIC time for tests (gpio_fake_edges).
 * Lines are requested as outputs, initially low; chip and lines are named, never numbered.
 * Errors: -errno, logged once with the chip label and line name. Threads: one caller per handle.
 * Limits: GPIO_MAX_LINES lines per handle; the fake keeps the first GPIO_FAKE_MAX_EDGES edges. */
#ifndef AVB_GPIO_H
#define AVB_GPIO_H
#include <stddef.h>
#include <stdint.h>

#define GPIO_MAX_LINES 8
#define GPIO_FAKE_MAX_EDGES 65536

struct gpio_out;
struct gpio_ops {
    const char *name;
    int (*open)(const char *chip_label, const char *const *names, int n, const char *consumer, struct gpio_out **out);
    int (*set)(struct gpio_out *g, int line, int value);
    void (*close)(struct gpio_out *g);
};

extern const struct gpio_ops gpio_ops_gpiod; /* the build's libgpiod backend (or the -ENOSYS one) */
extern const struct gpio_ops gpio_ops_fake;

/* The run-time version of the libgpiod the build links ("1.6.3"), NULL without libgpiod. */
const char *gpio_lib_version(void);

/* The fake for chip "fake", the libgpiod backend otherwise. */
const struct gpio_ops *gpio_backend_for(const char *chip_label);

int gpio_open(const struct gpio_ops *ops, const char *chip_label, const char *const *names, int n,
              const char *consumer, struct gpio_out **out);
int gpio_set(struct gpio_out *g, int line, int value);
void gpio_close(struct gpio_out *g);

/* The fake's record (one process-wide fake chip). */
struct gpio_edge { uint64_t t_ns; uint8_t line, value; };
const struct gpio_edge *gpio_fake_edges(uint32_t *n);
int gpio_fake_level(int line);        /* current level, -1 when not requested */
const char *gpio_fake_line_name(int line);
void gpio_fake_reset(void);
#endif
