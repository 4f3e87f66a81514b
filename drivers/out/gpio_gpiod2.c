/* SPDX-License-Identifier: Apache-2.0 */
/* gpio_gpiod2.c — the primitives of the GPIO HAL on libgpiod 2.x (uAPI v2): the chip is the
 * /dev/gpiochip* whose label matches, the lines are found by name and requested together as
 * outputs in one gpiod_line_request. Not compiled on its own: gpio.c includes the one backend of
 * the build and runs the open/set/close sequence on these primitives (their contract is in gpio.c). */
#include <dirent.h>
#include <errno.h>
#include <gpiod.h>
#include <stdio.h>
#include <string.h>

#define GPIO_BE_NAME "libgpiod 2"
#ifndef GPIO_BE_DEV_DIR
#define GPIO_BE_DEV_DIR "/dev" /* where the gpiochip* character devices are (a test points it elsewhere) */
#endif

struct gpio_be {
    struct gpiod_chip *chip;
    struct gpiod_line_request *req;
    unsigned int offset[GPIO_MAX_LINES];
};

/* Whether the chip at GPIO_BE_DEV_DIR/<name> is labelled label: the open chip, or NULL (closed). */
static struct gpiod_chip *chip_if_labelled(const char *name, const char *label)
{
    char path[300];
    snprintf(path, sizeof path, GPIO_BE_DEV_DIR "/%s", name);
    struct gpiod_chip *c = gpiod_chip_open(path);
    if (!c) return NULL;
    struct gpiod_chip_info *info = gpiod_chip_get_info(c);
    int match = info && !strcmp(gpiod_chip_info_get_label(info), label);
    if (info) gpiod_chip_info_free(info);
    if (!match) gpiod_chip_close(c);
    return match ? c : NULL;
}

static int gpio_be_chip_open(struct gpio_be *b, const char *label)
{
    DIR *d = opendir(GPIO_BE_DEV_DIR);
    if (!d) return -errno;
    struct dirent *e;
    while (!b->chip && (e = readdir(d)) != NULL)
        if (!strncmp(e->d_name, "gpiochip", 8)) b->chip = chip_if_labelled(e->d_name, label);
    closedir(d);
    return b->chip ? 0 : -ENOENT;
}

static int gpio_be_line_find(struct gpio_be *b, int i, const char *name)
{
    int off = gpiod_chip_get_line_offset_from_name(b->chip, name);
    if (off < 0) return -ENOENT;
    b->offset[i] = (unsigned int)off;
    return 0;
}

/* All n lines in one request, low (*bad = -1 when it fails: no line is requested then). */
static int gpio_be_request(struct gpio_be *b, int n, const char *consumer, int *bad)
{
    struct gpiod_line_settings *ls = gpiod_line_settings_new();
    struct gpiod_line_config *lc = gpiod_line_config_new();
    struct gpiod_request_config *rc = gpiod_request_config_new();
    int err = -ENOMEM;
    if (ls && lc && rc) {
        gpiod_line_settings_set_direction(ls, GPIOD_LINE_DIRECTION_OUTPUT);
        gpiod_line_settings_set_output_value(ls, GPIOD_LINE_VALUE_INACTIVE);
        gpiod_request_config_set_consumer(rc, consumer);
        err = gpiod_line_config_add_line_settings(lc, b->offset, (size_t)n, ls) ? -errno : 0;
        if (!err && !(b->req = gpiod_chip_request_lines(b->chip, rc, lc))) err = -errno;
    }
    if (rc) gpiod_request_config_free(rc);
    if (lc) gpiod_line_config_free(lc);
    if (ls) gpiod_line_settings_free(ls);
    *bad = -1;
    return err;
}

static int gpio_be_set(struct gpio_be *b, int i, int value)
{
    return gpiod_line_request_set_value(b->req, b->offset[i], value ? GPIOD_LINE_VALUE_ACTIVE : GPIOD_LINE_VALUE_INACTIVE)
               ? -errno : 0;
}

static void gpio_be_release(struct gpio_be *b)
{
    if (b->req) gpiod_line_request_release(b->req);
}

static void gpio_be_chip_close(struct gpio_be *b) { gpiod_chip_close(b->chip); }

static const char *gpio_be_version(void) { return gpiod_api_version(); } /* 2.x: gpiod_version_string is gone */
