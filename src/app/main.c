/* main.c — build/avatarbox: one binary, one subcommand per job (see commands.def). */
#include <stdio.h>
#include <string.h>
#include "app/commands.h"

struct command {
    const char *name;
    int (*fn)(int argc, char **argv);
    const char *help;
};

static const struct command commands[] = {
#define CMD(name, fn, help) { #name, fn, help },
#include "app/commands.def"
#undef CMD
};

static int usage(FILE *f)
{
    fprintf(f, "usage: avatarbox COMMAND [ARGS...]   (avatarbox COMMAND --help for details)\n\ncommands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(f, "  %-10s %s\n", commands[i].name, commands[i].help);
    return f == stdout ? 0 : 2;
}

int main(int argc, char **argv)
{
    if (argc < 2) return usage(stderr);
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) return usage(stdout);
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (!strcmp(argv[1], commands[i].name)) return commands[i].fn(argc - 1, argv + 1);
    fprintf(stderr, "avatarbox: unknown command '%s'\n", argv[1]);
    return usage(stderr);
}
