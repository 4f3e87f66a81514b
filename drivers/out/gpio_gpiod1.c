/* SPDX-License-Identifier: Apache-2.0 */
/* gpio_gpiod1.c — the GPIO HAL on libgpiod 1.6 (Debian 12: uAPI v1 character device). */
#include "out/gpio.h"
#include <errno.h>
#include <gpiod.h>
#include <stdlib.h>
#include <string.h>
#include "core/log.h"

struct gpio_out {
    struct gpio_handle_base base;
    struct gpiod_chip *chip;
    struct gpiod_line *line[GPIO_MAX_LINES];
    int n;
};

static void v1_close(struct gpio_out *g)
{
    for (int i = 0; i < g->n; i++)
        if (g->line[i]) { gpiod_line_set_value(g->line[i], 0); gpiod_line_release(g->line[i]); }
    if (g->chip) gpiod_chip_close(g->chip);
    free(g);
}

static int v1_open(const char *label, const char *const *names, int n, const char *consumer, struct gpio_out **out)
{
    struct gpio_out *g = gpio_handle_alloc(sizeof *g, &gpio_ops_gpiod);
    if (!g) return -ENOMEM;
    int err = 0;
    if (!(g->chip = gpiod_chip_open_by_label(label))) err = gpio_no_chip(label, errno);
    for (int i = 0; !err && i < n; i++, g->n++) {
        if (!(g->line[i] = gpiod_chip_find_line(g->chip, names[i]))) {
            err = gpio_no_line(label, names[i], errno);
            break;
        }
        if (gpiod_line_request_output(g->line[i], consumer, 0)) {
            err = -errno;
            LOG_E("gpio", "chip \"%s\" line \"%s\": cannot request it as an output: %s", label, names[i], strerror(-err));
            g->line[i] = NULL;
        }
    }
    if (err) {
        v1_close(g);
        return err;
    }
    *out = g;
    return 0;
}

static int v1_set(struct gpio_out *g, int line, int value)
{
    if (line < 0 || line >= g->n) return -EINVAL;
    return gpiod_line_set_value(g->line[line], !!value) ? -errno : 0;
}

const struct gpio_ops gpio_ops_gpiod = { "libgpiod 1.6", v1_open, v1_set, v1_close };

const char *gpio_lib_version(void) { return gpiod_version_string(); }
