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
    struct gpio_out *g = calloc(1, sizeof *g);
    if (!g) return -ENOMEM;
    g->base.ops = &gpio_ops_gpiod;
    g->chip = gpiod_chip_open_by_label(label);
    if (!g->chip) {
        int e = errno ? errno : ENOENT;
        LOG_E("gpio", "no GPIO chip labelled \"%s\" ([gpio] chip; gpiodetect lists them): %s", label, strerror(e));
        free(g);
        return -e;
    }
    for (int i = 0; i < n; i++, g->n++) {
        g->line[i] = gpiod_chip_find_line(g->chip, names[i]);
        if (!g->line[i]) {
            int e = errno ? errno : ENOENT;
            LOG_E("gpio", "chip \"%s\" has no line named \"%s\" ([gpio] *_line; gpioinfo lists them)", label, names[i]);
            v1_close(g);
            return -e;
        }
        if (gpiod_line_request_output(g->line[i], consumer, 0)) {
            int e = errno;
            LOG_E("gpio", "chip \"%s\" line \"%s\": cannot request it as an output: %s", label, names[i], strerror(e));
            g->line[i] = NULL;
            v1_close(g);
            return -e;
        }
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
