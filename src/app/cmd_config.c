/* SPDX-License-Identifier: Apache-2.0 */
/* cmd_config.c — `avatarbox config`: print the defaults, check a file, show the effective settings.
 *
 *   avatarbox config --defaults        documented defaults (the shipped config/avatarbox.conf format)
 *   avatarbox config --check FILE      load FILE; every bad line is reported as FILE:LINE: message
 *   avatarbox config [--set S.K=V]...  effective settings from the file found by core/paths.h
 *                                      ($AVATARBOX_CONFIG, /etc/avatarbox, the checkout's config/;
 *                                      none found = defaults), after overrides */
#include <stdio.h>
#include <string.h>
#include <unistd.h>
#include "app/commands.h"
#include "app/settings.h"

static int usage(FILE *f)
{
    fprintf(f, "usage: avatarbox config [--defaults | --check FILE | [--config FILE] [--set section.key=value]...]\n"
               "  --defaults     print every key with its documentation and default value\n"
               "  --check FILE   validate FILE against the schema (each bad line: FILE:LINE: message)\n"
               "  --config FILE  settings file to show (default $AVATARBOX_CONFIG, /etc/avatarbox/avatarbox.conf\n"
               "                 installed, the checkout's config/avatarbox.conf)\n"
               "  --set S.K=V    override one key after loading (repeatable)\n"
               "Without --defaults/--check, prints the effective settings in config-file form.\n");
    return f == stdout ? 0 : 2;
}

int cmd_config(int argc, char **argv)
{
    static struct avb_settings s; /* large (paths): not on the stack */
    const char *check = NULL, *path = NULL;
    int defaults = 0, nset = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) return usage(stdout);
        else if (!strcmp(argv[i], "--defaults")) defaults = 1;
        else if (!strcmp(argv[i], "--check") && i + 1 < argc) check = argv[++i];
        else if (!strcmp(argv[i], "--config") && i + 1 < argc) path = argv[++i];
        else if (!strcmp(argv[i], "--set") && i + 1 < argc) { i++; nset++; }
        else return usage(stderr);
    }
    if ((defaults && (check || path || nset)) || (check && (path || nset))) return usage(stderr);
    if (defaults)
        return avb_config_write(stdout, avb_settings_sections, avb_settings_nsections, NULL) ? 1 : 0;
    if (check) {
        if (avb_settings_load(&s, check)) {
            fprintf(stderr, "%s: invalid (see the messages above)\n", check);
            return 1;
        }
        printf("%s: ok\n", check);
        return 0;
    }
    if (!path) path = avb_settings_default_path(); /* NULL: none found, the defaults */
    if (avb_settings_load(&s, path)) return 1;
    for (int i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--set") && avb_settings_set(&s, argv[++i])) return 1;
    printf("# effective settings (%s)\n", path ? path : "defaults, no config file");
    return avb_config_write(stdout, avb_settings_sections, avb_settings_nsections, &s) ? 1 : 0;
}
