/* SPDX-License-Identifier: Apache-2.0 */
/* gpio_none.c — the GPIO HAL when the build found no libgpiod: every open fails with -ENOSYS. */
#include "out/gpio.h"
#include <errno.h>
#include "core/log.h"

static int none_open(const char *label, const char *const *names, int n, const char *consumer, struct gpio_out **out)
{
    (void)names; (void)n; (void)consumer; (void)out;
    LOG_E("gpio", "chip \"%s\": this build has no libgpiod (install libgpiod-dev and rebuild)", label);
    return -ENOSYS;
}
static int none_set(struct gpio_out *g, int line, int value) { (void)g; (void)line; (void)value; return -ENOSYS; }
static void none_close(struct gpio_out *g) { (void)g; }
const struct gpio_ops gpio_ops_gpiod = { "none", none_open, none_set, none_close };
const char *gpio_lib_version(void) { return NULL; }
