/* SPDX-License-Identifier: Apache-2.0 */
/* gpiod2_fake.c — the libgpiod 2.x calls of drivers/out/gpio_gpiod2.c (declared in
 * tests/out/gpiod2/gpiod.h), answered by the simulated chips of sim_chip.h: chip i is the file
 * gpiochip<i> in the folder the backend scans (GPIO_BE_DEV_DIR, which test_gpio_backends.sh points
 * at a scratch folder holding such files). Errors as libgpiod 2.x reports them: NULL or -1 with
 * errno. Test code. */
#include <errno.h>
#include <gpiod.h>
#include <stdlib.h>
#include <string.h>
#include "sim_chip.h"

struct gpiod_chip { int idx; };
struct gpiod_chip_info { const char *label; };
struct gpiod_line_settings { enum gpiod_line_direction dir; enum gpiod_line_value value; };
struct gpiod_line_config { unsigned int offset[SIM_LINES]; size_t n; struct gpiod_line_settings ls; };
struct gpiod_request_config { const char *consumer; };
struct gpiod_line_request { int chip; unsigned int offset[SIM_LINES]; size_t n; };

struct gpiod_chip *gpiod_chip_open(const char *path)
{
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    int c = strncmp(base, "gpiochip", 8) ? -1 : atoi(base + 8);
    if (c < 0 || c >= SIM_CHIPS) { errno = ENOENT; return NULL; }
    struct gpiod_chip *chip = calloc(1, sizeof *chip);
    if (!chip) return NULL;
    chip->idx = c;
    sim_open_chips++;
    return chip;
}

void gpiod_chip_close(struct gpiod_chip *chip) { sim_open_chips--; free(chip); }

struct gpiod_chip_info *gpiod_chip_get_info(struct gpiod_chip *chip)
{
    struct gpiod_chip_info *info = calloc(1, sizeof *info);
    if (info) info->label = sim_chip[chip->idx].label;
    return info;
}
const char *gpiod_chip_info_get_label(struct gpiod_chip_info *info) { return info->label; }
void gpiod_chip_info_free(struct gpiod_chip_info *info) { free(info); }

int gpiod_chip_get_line_offset_from_name(struct gpiod_chip *chip, const char *name)
{
    int i = sim_line_by_name(chip->idx, name);
    if (i < 0) errno = ENOENT;
    return i;
}

struct gpiod_line_settings *gpiod_line_settings_new(void) { return calloc(1, sizeof(struct gpiod_line_settings)); }
void gpiod_line_settings_free(struct gpiod_line_settings *settings) { free(settings); }
int gpiod_line_settings_set_direction(struct gpiod_line_settings *settings, enum gpiod_line_direction direction)
{
    settings->dir = direction;
    return 0;
}
int gpiod_line_settings_set_output_value(struct gpiod_line_settings *settings, enum gpiod_line_value value)
{
    settings->value = value;
    return 0;
}

struct gpiod_line_config *gpiod_line_config_new(void) { return calloc(1, sizeof(struct gpiod_line_config)); }
void gpiod_line_config_free(struct gpiod_line_config *config) { free(config); }
int gpiod_line_config_add_line_settings(struct gpiod_line_config *config, const unsigned int *offsets,
                                        size_t num_offsets, struct gpiod_line_settings *settings)
{
    if (config->n + num_offsets > SIM_LINES) { errno = EINVAL; return -1; }
    memcpy(config->offset + config->n, offsets, num_offsets * sizeof *offsets);
    config->n += num_offsets;
    config->ls = *settings;
    return 0;
}

struct gpiod_request_config *gpiod_request_config_new(void) { return calloc(1, sizeof(struct gpiod_request_config)); }
void gpiod_request_config_free(struct gpiod_request_config *config) { free(config); }
void gpiod_request_config_set_consumer(struct gpiod_request_config *config, const char *consumer)
{
    config->consumer = consumer;
}

struct gpiod_line_request *gpiod_chip_request_lines(struct gpiod_chip *chip, struct gpiod_request_config *req_cfg,
                                                    struct gpiod_line_config *line_cfg)
{
    struct sim_chip *c = &sim_chip[chip->idx];
    if (!req_cfg->consumer || line_cfg->ls.dir != GPIOD_LINE_DIRECTION_OUTPUT) { errno = EINVAL; return NULL; }
    for (size_t i = 0; i < line_cfg->n; i++)
        if ((int)line_cfg->offset[i] == c->refuse || c->requested[line_cfg->offset[i]]) { errno = EBUSY; return NULL; }
    struct gpiod_line_request *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    r->chip = chip->idx;
    r->n = line_cfg->n;
    memcpy(r->offset, line_cfg->offset, sizeof r->offset);
    for (size_t i = 0; i < r->n; i++) {
        c->requested[r->offset[i]] = 1;
        c->level[r->offset[i]] = line_cfg->ls.value == GPIOD_LINE_VALUE_ACTIVE;
    }
    sim_live_requests++;
    return r;
}

void gpiod_line_request_release(struct gpiod_line_request *request)
{
    for (size_t i = 0; i < request->n; i++) sim_chip[request->chip].requested[request->offset[i]] = 0;
    sim_live_requests--;
    free(request);
}

int gpiod_line_request_set_value(struct gpiod_line_request *request, unsigned int offset, enum gpiod_line_value value)
{
    struct sim_chip *c = &sim_chip[request->chip];
    int mine = 0;
    for (size_t i = 0; i < request->n; i++) mine |= request->offset[i] == offset;
    if (!mine || offset >= SIM_LINES) { errno = EINVAL; return -1; }
    c->level[offset] = value == GPIOD_LINE_VALUE_ACTIVE;
    c->sets[offset]++;
    return 0;
}

const char *gpiod_api_version(void) { return "2-sim"; }
