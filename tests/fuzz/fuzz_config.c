/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the INI settings parser (src/core/config.c) with a schema of every value type,
 * through the loader, the documentation checker and the one-line override. */
#include <stdbool.h>
#include <stdlib.h>
#include "fuzz_common.h"
#include "core/config.h"
#include "../support/cfg_schema.h"

struct misc { int count; char path[64]; };
struct all { struct misc misc; struct net net; };
static const struct avb_cfg_key misc_keys[] = {
    AVB_CFG_INT(struct misc, count, -10, 10, "-3", "a count"),
    AVB_CFG_STRING(struct misc, path, "a/b", "a path"),
    { 0 },
};
static int validate(const void *p, const char *file) { (void)file; return ((const struct misc *)p)->count == 7 ? -22 : 0; }
static const struct avb_cfg_section sections[] = {
    { "misc", misc_keys, offsetof(struct all, misc), "misc", validate },
    { "net", tcfg_net_keys, offsetof(struct all, net), "net", NULL },
};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fz_input_path(data, size);
    if (!path) return 0;
    struct all a;
    memset(&a, 0x55, sizeof a);
    avb_config_load(path, sections, 2, &a);
    if (!memchr(a.net.name, 0, sizeof a.net.name) || !memchr(a.misc.path, 0, sizeof a.misc.path)) abort(); /* terminated */
    avb_config_check_documented(path, sections, 2);
    char line[AVB_CFG_LINE_MAX + 64];
    size_t n = size < sizeof line - 1 ? size : sizeof line - 1;
    memcpy(line, data, n);
    line[n] = 0;
    avb_config_set(line, "fuzz", sections, 2, &a);
    return 0;
}
