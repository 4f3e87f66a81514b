/* SPDX-License-Identifier: Apache-2.0 */
/* blend_cfg.h — the [blend] section of config/avatarbox.conf: the blendshape stage of the loop. */
#ifndef AVB_BLEND_CFG_H
#define AVB_BLEND_CFG_H
#include <stdbool.h>
#include "core/config.h"

#define BLEND_PATH_MAX 200
struct blend_settings {
    bool enabled;
    char basis[BLEND_PATH_MAX];     /* the fixed-point basis blob (avatarbox basis) */
    char schedule[BLEND_PATH_MAX];  /* weight schedule driving the faces until the AU engine; "" = built-in demo */
};
extern const struct avb_cfg_key blend_cfg_keys[];
#endif
