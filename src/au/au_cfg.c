/* SPDX-License-Identifier: Apache-2.0 */
/* au_cfg.c — the [au] section schema (its own file so the settings tests link it alone). */
#include "au/au.h"
#include <string.h>

#define AS struct au_settings
const struct avb_cfg_key au_cfg_keys[] = {
#include "au/au_settings.def"
    { 0 },
};
#undef AS

void au_settings_default(struct au_settings *s)
{
    struct avb_cfg_section sec = { "au", au_cfg_keys, 0, "", NULL };
    memset(s, 0, sizeof *s);
    avb_config_defaults(&sec, 1, s);
}
