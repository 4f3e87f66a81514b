/* SPDX-License-Identifier: Apache-2.0 */
/* commands.h — subcommand entry points (see commands.def): the kiosk ones in src/app/cmd_*.c, the
 * host-only ones in src/host/cmd/cmd_*.c, declared only in a build that has them (not AVB_KIOSK).
 * AVB_BUILD_KIND names the build for `avatarbox version` and the messages of main.c. */
#ifndef AVB_COMMANDS_H
#define AVB_COMMANDS_H
#define AVB_CMD_DECL_KIOSK(fn) int fn(int argc, char **argv);
#ifdef AVB_KIOSK
#define AVB_CMD_DECL_HOST(fn)
#define AVB_BUILD_KIND "kiosk"
#else
#define AVB_CMD_DECL_HOST(fn) int fn(int argc, char **argv);
#define AVB_BUILD_KIND "host"
#endif
#define CMD(name, fn, scope, help) AVB_CMD_DECL_##scope(fn)
#include "app/commands.def"
#undef CMD
#endif
