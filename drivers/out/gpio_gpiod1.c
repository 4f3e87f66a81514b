/* SPDX-License-Identifier: Apache-2.0 */
/* gpio_gpiod1.c — the primitives of the GPIO HAL on libgpiod 1.6 (Debian 12: uAPI v1 character
 * device). Not compiled on its own: gpio.c includes the one backend of the build and runs the
 * open/set/close sequence on these primitives (their contract is in gpio.c). */
#include <errno.h>
#include <gpiod.h>

#define GPIO_BE_NAME "libgpiod 1.6"

struct gpio_be {
    struct gpiod_chip *chip;
    struct gpiod_line *line[GPIO_MAX_LINES];
    int n_req; /* lines 0..n_req-1 are requested */
};

static int gpio_be_chip_open(struct gpio_be *b, const char *label)
{
    b->chip = gpiod_chip_open_by_label(label);
    return b->chip ? 0 : -(errno ? errno : ENOENT);
}

static int gpio_be_line_find(struct gpio_be *b, int i, const char *name)
{
    b->line[i] = gpiod_chip_find_line(b->chip, name);
    return b->line[i] ? 0 : -(errno ? errno : ENOENT);
}

/* One request per line, in order: the line that fails is *bad, the ones before it stay requested. */
static int gpio_be_request(struct gpio_be *b, int n, const char *consumer, int *bad)
{
    for (; b->n_req < n; b->n_req++)
        if (gpiod_line_request_output(b->line[b->n_req], consumer, 0)) {
            *bad = b->n_req;
            return -errno;
        }
    return 0;
}

static int gpio_be_set(struct gpio_be *b, int i, int value)
{
    return gpiod_line_set_value(b->line[i], value) ? -errno : 0;
}

static void gpio_be_release(struct gpio_be *b)
{
    for (int i = 0; i < b->n_req; i++) gpiod_line_release(b->line[i]);
}

static void gpio_be_chip_close(struct gpio_be *b) { gpiod_chip_close(b->chip); }

static const char *gpio_be_version(void) { return gpiod_version_string(); }
