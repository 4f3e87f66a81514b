/* SPDX-License-Identifier: Apache-2.0 */
/* cmd_panel.h — the options of the commands that render avatar panels (display, preview): the
 * basis, a video file, a framebuffer and the size of one panel. One struct, one option list, so the
 * commands name and bound them alike.
 *
 * Use (T is the command's option struct, m its struct cmd_panel_opts member):
 *   static const struct avb_cli_opt tab[] = { CMD_PANEL_OPTS(struct opts, pan), ..., { 0 } };
 *   struct opts o = { .pan = CMD_PANEL_DEFAULTS };
 * Limits: a panel is 32..1024 px a side; the default 320x360. Header only, no state.
 */
#ifndef CMD_PANEL_H
#define CMD_PANEL_H
#include "core/cli.h"

struct cmd_panel_opts {
    const char *basis;    /* --basis: "" = the installed one (core/paths.h) */
    const char *out;      /* --out: the video file */
    const char *fb;       /* --fb: a framebuffer device */
    const char *fb_geom;  /* --fb-geometry WxHxBPP: --fb is a regular file of this geometry */
    struct avb_cli_size panel; /* --size WxH of one panel */
};

#define CMD_PANEL_DEFAULTS { .basis = "", .panel = { 320, 360 } }

#define CMD_PANEL_OPTS(T, m)                          \
    AVB_CLI_STR(T, m.basis, "--basis"),               \
    AVB_CLI_STR(T, m.out, "--out"),                   \
    AVB_CLI_STR(T, m.fb, "--fb"),                     \
    AVB_CLI_STR(T, m.fb_geom, "--fb-geometry"),       \
    AVB_CLI_SIZE(T, m.panel, "--size", 32, 1024)

#endif
