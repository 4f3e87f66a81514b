/* SPDX-License-Identifier: Apache-2.0 */
/* gpio.c — the GPIO HAL (gpio.h): the one open / set / close sequence on the build's libgpiod
 * backend, and the in-memory fake chip.
 *
 * Backends are chosen at compile time, one per build: drivers/out/module.mk passes the major
 * version of pkg-config's libgpiod as AVB_GPIOD_MAJOR and this file includes gpio_gpiod1.c (1.x),
 * gpio_gpiod2.c (2.x) or gpio_none.c (no libgpiod). A backend provides only its API's primitives,
 * all static, on `struct gpio_be` (its handles of one chip and its lines, zeroed before use):
 *   GPIO_BE_NAME                        its name (gpio_ops_gpiod.name)
 *   gpio_be_chip_open(b, label)         the chip labelled label: 0, -ENOENT (none), -ENOSYS (no libgpiod), -errno
 *   gpio_be_line_find(b, i, name)       line i is the chip's line named name: 0, -ENOENT, -errno
 *   gpio_be_request(b, n, consumer, &bad)  lines 0..n-1 as outputs, low: 0, or -errno with bad the
 *                                       line that failed (-1: the lines are requested together)
 *   gpio_be_set(b, i, value)            line i to 0 / 1 after the request: 0 or -errno, no allocation
 *   gpio_be_release(b)                  frees what was requested (nothing: no-op)
 *   gpio_be_chip_close(b)               closes the chip gpio_be_chip_open opened
 *   gpio_be_version()                   the run-time library version, NULL without libgpiod
 * The sequence (allocate the handle, open the chip by its label, find each named line, request
 * the outputs, close on any error; set; close driving the lines low) and every message, naming the
 * chip label and the line, are written here once. */
#include "out/gpio.h"
#include <errno.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/clock.h"
#include "core/log.h"

#if !defined(AVB_GPIOD_MAJOR)
#include "gpio_none.c"
#elif AVB_GPIOD_MAJOR == 1
#include "gpio_gpiod1.c"
#else
#include "gpio_gpiod2.c"
#endif

/* A handle of either kind: the libgpiod one (heap, at open) or the fake (static). */
struct gpio_out {
    const struct gpio_ops *ops;
    struct gpio_be be;
    int chip_open;
    int n; /* lines, once every one is requested */
};

const struct gpio_ops *gpio_backend_for(const char *chip_label)
{
    return strcmp(chip_label, "fake") == 0 ? &gpio_ops_fake : &gpio_ops_gpiod;
}

int gpio_open(const struct gpio_ops *ops, const char *chip_label, const char *const *names, int n,
              const char *consumer, struct gpio_out **out)
{
    *out = NULL;
    if (n < 1 || n > GPIO_MAX_LINES) return -EINVAL;
    return ops->open(chip_label, names, n, consumer, out);
}

int gpio_set(struct gpio_out *g, int line, int value)
{
    if (!g) return -EBADF;
    return g->ops->set(g, line, value);
}

void gpio_close(struct gpio_out *g)
{
    if (g) g->ops->close(g);
}

/* ---- the sequence on the build's libgpiod backend ---- */
static void lib_close(struct gpio_out *g)
{
    for (int i = 0; i < g->n; i++) gpio_be_set(&g->be, i, 0); /* the lines are left low */
    gpio_be_release(&g->be);
    if (g->chip_open) gpio_be_chip_close(&g->be);
    free(g);
}

static int lib_chip_open(struct gpio_out *g, const char *label)
{
    int e = gpio_be_chip_open(&g->be, label);
    if (e == -ENOSYS)
        LOG_E("gpio", "chip \"%s\": this build has no libgpiod (install libgpiod-dev and rebuild)", label);
    else if (e)
        LOG_E("gpio", "no GPIO chip labelled \"%s\" ([gpio] chip; gpiodetect lists them): %s", label, strerror(-e));
    g->chip_open = !e;
    return e;
}

static int lib_lines_find(struct gpio_out *g, const char *label, const char *const *names, int n)
{
    for (int i = 0; i < n; i++) {
        int e = gpio_be_line_find(&g->be, i, names[i]);
        if (e) {
            LOG_E("gpio", "chip \"%s\" has no line named \"%s\" ([gpio] *_line; gpioinfo lists them): %s", label,
                  names[i], strerror(-e));
            return e;
        }
    }
    return 0;
}

static int lib_lines_request(struct gpio_out *g, const char *label, const char *const *names, int n, const char *consumer)
{
    int bad = -1;
    int e = gpio_be_request(&g->be, n, consumer, &bad);
    if (!e) return 0;
    if (bad >= 0) {
        LOG_E("gpio", "chip \"%s\" line \"%s\": cannot request it as an output: %s", label, names[bad], strerror(-e));
        return e;
    }
    char list[GPIO_MAX_LINES * 52] = "";
    for (int i = 0, k = 0; i < n && k < (int)sizeof list; i++)
        k += snprintf(list + k, sizeof list - (size_t)k, "%s\"%s\"", i ? ", " : "", names[i]);
    LOG_E("gpio", "chip \"%s\": cannot request lines %s as outputs: %s", label, list, strerror(-e));
    return e;
}

static int lib_open(const char *label, const char *const *names, int n, const char *consumer, struct gpio_out **out)
{
    struct gpio_out *g = calloc(1, sizeof *g);
    if (!g) return -ENOMEM;
    g->ops = &gpio_ops_gpiod;
    int e = lib_chip_open(g, label);
    if (!e) e = lib_lines_find(g, label, names, n);
    if (!e) e = lib_lines_request(g, label, names, n, consumer);
    if (e) {
        lib_close(g);
        return e;
    }
    g->n = n;
    *out = g;
    return 0;
}

static int lib_set(struct gpio_out *g, int line, int value)
{
    if (line < 0 || line >= g->n) return -EINVAL;
    return gpio_be_set(&g->be, line, !!value);
}

const struct gpio_ops gpio_ops_gpiod = { GPIO_BE_NAME, lib_open, lib_set, lib_close };

const char *gpio_lib_version(void) { return gpio_be_version(); }

/* ---- the fake: static storage, one chip per process ---- */
static struct gpio_out fake_handle = { &gpio_ops_fake, { 0 }, 0, 0 };
static struct {
    int n_lines, open;
    char names[GPIO_MAX_LINES][48];
    int level[GPIO_MAX_LINES];
    struct gpio_edge edge[GPIO_FAKE_MAX_EDGES];
    _Atomic uint32_t n_edges;
} fake;

static int fake_open(const char *chip_label, const char *const *names, int n, const char *consumer, struct gpio_out **out)
{
    (void)chip_label;
    if (fake.open) { LOG_E("gpio", "fake chip: already requested (by %s)", consumer); return -EBUSY; }
    fake.n_lines = n;
    for (int i = 0; i < n; i++) {
        strncpy(fake.names[i], names[i], sizeof fake.names[i] - 1);
        fake.level[i] = 0;
    }
    fake.open = 1;
    *out = &fake_handle;
    return 0;
}

static int fake_set(struct gpio_out *g, int line, int value)
{
    (void)g;
    if (line < 0 || line >= fake.n_lines || !fake.open) return -EINVAL;
    value = !!value;
    if (fake.level[line] == value) return 0;
    fake.level[line] = value;
    uint32_t k = atomic_load_explicit(&fake.n_edges, memory_order_relaxed);
    if (k < GPIO_FAKE_MAX_EDGES) {
        fake.edge[k] = (struct gpio_edge){ avb_now_ns(), (uint8_t)line, (uint8_t)value };
        atomic_store_explicit(&fake.n_edges, k + 1, memory_order_release);
    }
    return 0;
}

static void fake_close(struct gpio_out *g)
{
    (void)g;
    for (int i = 0; i < fake.n_lines; i++) fake_set(g, i, 0);
    fake.open = 0;
}

const struct gpio_ops gpio_ops_fake = { "fake", fake_open, fake_set, fake_close };

const struct gpio_edge *gpio_fake_edges(uint32_t *n)
{
    *n = atomic_load_explicit(&fake.n_edges, memory_order_acquire);
    return fake.edge;
}
int gpio_fake_level(int line) { return line >= 0 && line < fake.n_lines ? fake.level[line] : -1; }
const char *gpio_fake_line_name(int line) { return line >= 0 && line < fake.n_lines ? fake.names[line] : NULL; }
void gpio_fake_reset(void)
{
    fake.open = 0;
    fake.n_lines = 0;
    atomic_store(&fake.n_edges, 0);
}
