/* SPDX-License-Identifier: Apache-2.0 */
/* gpiod1_fake.c — the libgpiod 1.6 calls of drivers/out/gpio_gpiod1.c, compiled against the
 * system's gpiod.h and answered by the simulated chips of sim_chip.h instead of the kernel
 * (test_gpio_backends.sh links it in place of -lgpiod). Errors as libgpiod 1.6 reports them: NULL
 * or -1 with errno. Test code. */
#include <errno.h>
#include <gpiod.h>
#include <stdlib.h>
#include "sim_chip.h"

struct gpiod_line { int chip, off; };
struct gpiod_chip { int idx; struct gpiod_line line[SIM_LINES]; };

struct gpiod_chip *gpiod_chip_open_by_label(const char *label)
{
    int c = sim_chip_by_label(label);
    if (c < 0) { errno = ENOENT; return NULL; }
    struct gpiod_chip *chip = calloc(1, sizeof *chip);
    if (!chip) return NULL;
    chip->idx = c;
    for (int i = 0; i < SIM_LINES; i++) chip->line[i] = (struct gpiod_line){ c, i };
    sim_open_chips++;
    return chip;
}

/* Lines still requested stay counted: the HAL releases its lines itself, before the close. */
void gpiod_chip_close(struct gpiod_chip *chip)
{
    sim_open_chips--;
    free(chip);
}

struct gpiod_line *gpiod_chip_find_line(struct gpiod_chip *chip, const char *name)
{
    int i = sim_line_by_name(chip->idx, name);
    if (i < 0) { errno = ENOENT; return NULL; }
    return &chip->line[i];
}

int gpiod_line_request_output(struct gpiod_line *line, const char *consumer, int default_val)
{
    struct sim_chip *c = &sim_chip[line->chip];
    if (!consumer || c->refuse == line->off || c->requested[line->off]) { errno = EBUSY; return -1; }
    c->requested[line->off] = 1;
    c->level[line->off] = !!default_val;
    sim_live_requests++;
    return 0;
}

int gpiod_line_set_value(struct gpiod_line *line, int value)
{
    struct sim_chip *c = &sim_chip[line->chip];
    if (!c->requested[line->off]) { errno = EPERM; return -1; }
    c->level[line->off] = !!value;
    c->sets[line->off]++;
    return 0;
}

void gpiod_line_release(struct gpiod_line *line)
{
    struct sim_chip *c = &sim_chip[line->chip];
    if (c->requested[line->off]) { c->requested[line->off] = 0; sim_live_requests--; }
}

const char *gpiod_version_string(void) { return "1.6-sim"; }
