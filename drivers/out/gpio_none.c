/* SPDX-License-Identifier: Apache-2.0 */
/* gpio_none.c — the primitives of the GPIO HAL when the build found no libgpiod: opening a chip
 * fails with -ENOSYS (gpio.c says so, naming the chip). Not compiled on its own: gpio.c includes
 * the one backend of the build (the primitives' contract is in gpio.c). */
#include <errno.h>

#define GPIO_BE_NAME "none"

struct gpio_be { int unused; };

static int gpio_be_chip_open(struct gpio_be *b, const char *label) { (void)b; (void)label; return -ENOSYS; }
static int gpio_be_line_find(struct gpio_be *b, int i, const char *name) { (void)b; (void)i; (void)name; return -ENOSYS; }
static int gpio_be_request(struct gpio_be *b, int n, const char *consumer, int *bad)
{
    (void)b; (void)n; (void)consumer;
    *bad = -1;
    return -ENOSYS;
}
static int gpio_be_set(struct gpio_be *b, int i, int value) { (void)b; (void)i; (void)value; return -ENOSYS; }
static void gpio_be_release(struct gpio_be *b) { (void)b; }
static void gpio_be_chip_close(struct gpio_be *b) { (void)b; }
static const char *gpio_be_version(void) { return NULL; }
