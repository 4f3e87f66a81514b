/* SPDX-License-Identifier: Apache-2.0 */
/* blend_cfg.c — the [blend] section schema (its own file so the settings tests link it alone). */
#include "blend/blend_cfg.h"

#define BS struct blend_settings
const struct avb_cfg_key blend_cfg_keys[] = {
    AVB_CFG_BOOL(BS, enabled, "true", "evaluate the blendshape mesh v = v0 + sum w dv of every tracked face on every video frame"),
    AVB_CFG_STRING(BS, basis, "", "the fixed-point blendshape basis (made by avatarbox basis at build time); empty = basis/face.avbs of $AVATARBOX_DATA_DIR, of the install (share/avatarbox) or of the checkout's build (docs/install.md)"),
    AVB_CFG_STRING(BS, schedule, "", "weight schedule (docs/blendshapes.md) that drives the faces until the AU engine does; empty = the built-in demo"),
    { 0 },
};
#undef BS
