/* SPDX-License-Identifier: Apache-2.0 */
/* main.c — build/avatarbox: one binary, one subcommand per job (see commands.def). A kiosk build
 * (AVB_KIOSK) has the KIOSK commands only: a HOST command is named with a message and exit 2, and
 * the help lists only the commands this build has. */
#include <stdio.h>
#include <string.h>
#include "app/commands.h"
#include "board.h"

struct command {
    const char *name;
    int (*fn)(int argc, char **argv);   /* NULL: left out of this build */
    const char *help;
};

#define AVB_CMD_FN_KIOSK(fn) fn
#ifdef AVB_KIOSK
#define AVB_CMD_FN_HOST(fn) NULL
#else
#define AVB_CMD_FN_HOST(fn) fn
#endif

static const struct command commands[] = {
#define CMD(name, fn, scope, help) { #name, AVB_CMD_FN_##scope(fn), help },
#include "app/commands.def"
#undef CMD
};

static int usage(FILE *f)
{
    fprintf(f, "usage: avatarbox COMMAND [ARGS...]   (avatarbox COMMAND --help for details)\n\ncommands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (commands[i].fn) fprintf(f, "  %-10s %s\n", commands[i].name, commands[i].help);
    return f == stdout ? 0 : 2;
}

int main(int argc, char **argv)
{
    if (argc < 2) return usage(stderr);
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) return usage(stdout);
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++) {
        if (strcmp(argv[1], commands[i].name)) continue;
        if (commands[i].fn) return commands[i].fn(argc - 1, argv + 1);
        fprintf(stderr, "avatarbox: '%s' is a host-only command; this build (board %s, " AVB_BUILD_KIND
                ") leaves it out: use the host build (make, build/avatarbox)\n", argv[1], BOARD_NAME);
        return 2;
    }
    fprintf(stderr, "avatarbox: unknown command '%s'\n", argv[1]);
    return usage(stderr);
}
