/* SPDX-License-Identifier: Apache-2.0 */
/* cfg_schema.h — the settings schema the config tests and the config fuzzer share: one [net]
 * section with a value of every type the loader knows (int, double, bool, string, enum with and
 * without codes), defaults and bounds the tests check against.
 *
 *   struct all { struct misc misc; struct net net; };                   (the caller's sections)
 *   { "net", tcfg_net_keys, offsetof(struct all, net), "network section", NULL }
 *
 * port 1..65535 (9000), gain -1.0..2.5 (0.5), on (yes), name at most 7 characters (box),
 * mode fast|slow (slow), led off|green|blink stored as 0|1|6 (green -> 1). Header only. */
#ifndef TESTS_CFG_SCHEMA_H
#define TESTS_CFG_SCHEMA_H
#include <stdbool.h>
#include "core/config.h"

struct net { int port; double gain; bool on; char name[8]; int mode; int led; };

static const char *const tcfg_modes[] = { "fast", "slow", NULL };
static const char *const tcfg_leds[] = { "off", "green", "blink", NULL };
static const int tcfg_led_codes[] = { 0, 1, 6 };
static const struct avb_cfg_key tcfg_net_keys[] = {
    AVB_CFG_INT(struct net, port, 1, 65535, "9000", "UDP port"),
    AVB_CFG_DOUBLE(struct net, gain, -1.0, 2.5, "0.5", "gain"),
    AVB_CFG_BOOL(struct net, on, "yes", "enabled"),
    AVB_CFG_STRING(struct net, name, "box", "name, 7 characters at most"),
    AVB_CFG_ENUM(struct net, mode, tcfg_modes, NULL, "slow", "mode"),
    AVB_CFG_ENUM(struct net, led, tcfg_leds, tcfg_led_codes, "green", "led code"),
    { 0 },
};
#endif
