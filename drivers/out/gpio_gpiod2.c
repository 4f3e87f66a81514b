/* SPDX-License-Identifier: Apache-2.0 */
/* gpio_gpiod2.c — the GPIO HAL on libgpiod 2.x (uAPI v2): the chip is the /dev/gpiochip* whose
 * label matches, the lines are found by name and requested together as outputs. */
#include "out/gpio.h"
#include <dirent.h>
#include <errno.h>
#include <gpiod.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/log.h"

struct gpio_out {
    struct gpio_handle_base base;
    struct gpiod_chip *chip;
    struct gpiod_line_request *req;
    unsigned int offset[GPIO_MAX_LINES];
    int n;
};

static struct gpiod_chip *open_by_label(const char *label)
{
    DIR *d = opendir("/dev");
    if (!d) return NULL;
    struct dirent *e;
    struct gpiod_chip *found = NULL;
    while (!found && (e = readdir(d)) != NULL) {
        if (strncmp(e->d_name, "gpiochip", 8)) continue;
        char path[300];
        snprintf(path, sizeof path, "/dev/%s", e->d_name);
        struct gpiod_chip *c = gpiod_chip_open(path);
        if (!c) continue;
        struct gpiod_chip_info *info = gpiod_chip_get_info(c);
        if (info && !strcmp(gpiod_chip_info_get_label(info), label)) found = c;
        if (info) gpiod_chip_info_free(info);
        if (!found) gpiod_chip_close(c);
    }
    closedir(d);
    if (!found) errno = ENOENT;
    return found;
}

static void v2_close(struct gpio_out *g)
{
    if (g->req) {
        for (int i = 0; i < g->n; i++) gpiod_line_request_set_value(g->req, g->offset[i], GPIOD_LINE_VALUE_INACTIVE);
        gpiod_line_request_release(g->req);
    }
    if (g->chip) gpiod_chip_close(g->chip);
    free(g);
}

static int v2_open(const char *label, const char *const *names, int n, const char *consumer, struct gpio_out **out)
{
    struct gpio_out *g = gpio_handle_alloc(sizeof *g, &gpio_ops_gpiod);
    if (!g) return -ENOMEM;
    int err = 0;
    if (!(g->chip = open_by_label(label))) err = gpio_no_chip(label, ENOENT);
    for (int i = 0; !err && i < n; i++) {
        int off = gpiod_chip_get_line_offset_from_name(g->chip, names[i]);
        if (off < 0) err = gpio_no_line(label, names[i], ENOENT);
        else g->offset[i] = (unsigned int)off;
    }
    if (err) {
        v2_close(g);
        return err;
    }
    struct gpiod_line_settings *ls = gpiod_line_settings_new();
    struct gpiod_line_config *lc = gpiod_line_config_new();
    struct gpiod_request_config *rc = gpiod_request_config_new();
    err = -ENOMEM;
    if (ls && lc && rc) {
        gpiod_line_settings_set_direction(ls, GPIOD_LINE_DIRECTION_OUTPUT);
        gpiod_line_settings_set_output_value(ls, GPIOD_LINE_VALUE_INACTIVE);
        gpiod_request_config_set_consumer(rc, consumer);
        err = gpiod_line_config_add_line_settings(lc, g->offset, (size_t)n, ls) ? -errno : 0;
        if (!err) {
            g->req = gpiod_chip_request_lines(g->chip, rc, lc);
            if (!g->req) err = -errno;
        }
    }
    if (rc) gpiod_request_config_free(rc);
    if (lc) gpiod_line_config_free(lc);
    if (ls) gpiod_line_settings_free(ls);
    if (err) {
        LOG_E("gpio", "chip \"%s\": cannot request %d lines as outputs: %s", label, n, strerror(-err));
        v2_close(g);
        return err;
    }
    g->n = n;
    *out = g;
    return 0;
}

static int v2_set(struct gpio_out *g, int line, int value)
{
    if (line < 0 || line >= g->n) return -EINVAL;
    return gpiod_line_request_set_value(g->req, g->offset[line],
                                        value ? GPIOD_LINE_VALUE_ACTIVE : GPIOD_LINE_VALUE_INACTIVE) ? -errno : 0;
}

const struct gpio_ops gpio_ops_gpiod = { "libgpiod 2", v2_open, v2_set, v2_close };

const char *gpio_lib_version(void) { return gpiod_api_version(); } /* libgpiod 2.x: gpiod_version_string is gone */
