/* SPDX-License-Identifier: Apache-2.0 */
/* test_gpio_seq.c — the GPIO HAL's one open / set / close sequence (drivers/out/gpio.c) on a
 * libgpiod backend, run against simulated chips (gpiod_fake/): test_gpio_backends.sh builds it once
 * with gpio_gpiod1.c over gpiod1_fake.c and once with gpio_gpiod2.c over gpiod2_fake.c. Lines are
 * found by name on the chip found by its label, requested low, driven, and left low, released and
 * closed by gpio_close; a missing chip, a missing line and a refused request fail with a message
 * naming the chip label and the line, and leave nothing open. */
#include <errno.h>
#include "../support/test.h"
#include "../support/log_capture.h"
#include "gpiod_fake/sim_chip.h"
#include "out/gpio.h"

static const char *names[] = { "avb-heartbeat", "avb-face" }; /* lines 2 and 0 of chip "avb-sim" */

static int nothing_left(void) { return sim_open_chips == 0 && sim_live_requests == 0; }

TEST(lines_by_name_driven_then_left_low_and_closed)
{
    sim_reset();
    struct gpio_out *g = NULL;
    CHECK_EQ_INT(gpio_open(&gpio_ops_gpiod, "avb-sim", names, 2, "avatarbox-test", &g), 0);
    struct sim_chip *c = &sim_chip[1];
    CHECK(c->requested[2] && c->requested[0] && !c->requested[1]);
    CHECK(c->level[2] == 0 && c->level[0] == 0); /* requested low */
    CHECK_EQ_INT(sim_open_chips, 1);
    CHECK_EQ_INT(gpio_set(g, 0, 1), 0);
    CHECK_EQ_INT(c->level[2], 1);
    CHECK_EQ_INT(gpio_set(g, 1, 5), 0);          /* any non-zero value is high */
    CHECK_EQ_INT(c->level[0], 1);
    CHECK_EQ_INT(gpio_set(g, 0, 0), 0);
    CHECK_EQ_INT(c->level[2], 0);
    CHECK_EQ_INT(gpio_set(g, 2, 1), -EINVAL);    /* only the lines asked for */
    CHECK_EQ_INT(c->level[1], 0);
    gpio_close(g);
    CHECK(c->level[0] == 0 && c->level[2] == 0); /* driven low before the release */
    CHECK(!c->requested[0] && !c->requested[2]);
    CHECK(nothing_left());
    CHECK(gpio_lib_version() != NULL);
}

/* An open that must fail: its error, with its message in logbuf; it hands back no handle and
 * leaves no chip open and no line requested. */
static int open_fails(const char *label, const char *const *lines, int n)
{
    struct gpio_out *g = (struct gpio_out *)&g;
    capture_start();
    int r = gpio_open(&gpio_ops_gpiod, label, lines, n, "avatarbox-test", &g);
    capture_stop();
    CHECK(g == NULL);
    CHECK(nothing_left());
    return r;
}

TEST(a_missing_chip_is_named_and_nothing_is_left_open)
{
    sim_reset();
    CHECK_EQ_INT(open_fails("avb-absent", names, 2), -ENOENT);
    CHECK(strstr(logbuf, "\"avb-absent\"") != NULL);
}

TEST(a_missing_line_is_named_with_its_chip)
{
    sim_reset();
    const char *wrong[] = { "avb-face", "avb-no-such-line" };
    CHECK_EQ_INT(open_fails("avb-sim", wrong, 2), -ENOENT);
    CHECK(strstr(logbuf, "\"avb-sim\"") != NULL && strstr(logbuf, "\"avb-no-such-line\"") != NULL);
}

TEST(a_refused_request_is_named_and_releases_the_others)
{
    sim_reset();
    sim_chip[1].refuse = 0; /* avb-face busy */
    CHECK_EQ_INT(open_fails("avb-sim", names, 2), -EBUSY);
    CHECK(strstr(logbuf, "\"avb-sim\"") != NULL && strstr(logbuf, "\"avb-face\"") != NULL);
    CHECK(!sim_chip[1].requested[2]); /* the heartbeat line, requested or not, is free again */
}

int main(void)
{
    RUN(lines_by_name_driven_then_left_low_and_closed);
    RUN(a_missing_chip_is_named_and_nothing_is_left_open);
    RUN(a_missing_line_is_named_with_its_chip);
    RUN(a_refused_request_is_named_and_releases_the_others);
    return test_summary();
}
