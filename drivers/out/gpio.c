/* SPDX-License-Identifier: Apache-2.0 */
/* gpio.c — HAL dispatch and the in-memory fake chip (gpio.h). */
#include "out/gpio.h"
#include <errno.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include "core/clock.h"
#include "core/log.h"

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
    return ((struct gpio_handle_base *)g)->ops->set(g, line, value);
}

void gpio_close(struct gpio_out *g)
{
    if (g) ((struct gpio_handle_base *)g)->ops->close(g);
}

void *gpio_handle_alloc(size_t size, const struct gpio_ops *ops)
{
    struct gpio_handle_base *b = calloc(1, size);
    if (b) b->ops = ops;
    return b;
}

int gpio_no_chip(const char *chip_label, int e)
{
    e = e ? e : ENOENT;
    LOG_E("gpio", "no GPIO chip labelled \"%s\" ([gpio] chip; gpiodetect lists them): %s", chip_label, strerror(e));
    return -e;
}

int gpio_no_line(const char *chip_label, const char *name, int e)
{
    e = e ? e : ENOENT;
    LOG_E("gpio", "chip \"%s\" has no line named \"%s\" ([gpio] *_line; gpioinfo lists them)", chip_label, name);
    return -e;
}

/* ---- the fake: static storage, one chip per process ---- */
struct gpio_out {
    struct gpio_handle_base base;
};
static struct gpio_out fake_handle = { { &gpio_ops_fake } };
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
