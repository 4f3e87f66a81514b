/* SPDX-License-Identifier: Apache-2.0 */
/* main.c — build/blendtool: `basis` and `preview` without the rest of build/avatarbox, so the build
 * rules that make the basis blob (EXTRA_ALL) do not depend on every other stage compiling. The
 * commands are the same code as `avatarbox basis` / `avatarbox preview` (src/host/cmd/cmd_basis.c, cmd_preview.c). */
#include <stdio.h>
#include <string.h>

int cmd_basis(int argc, char **argv);
int cmd_preview(int argc, char **argv);

int main(int argc, char **argv)
{
    if (argc >= 2 && !strcmp(argv[1], "basis")) return cmd_basis(argc - 1, argv + 1);
    if (argc >= 2 && !strcmp(argv[1], "preview")) return cmd_preview(argc - 1, argv + 1);
    fprintf(stderr, "usage: blendtool basis|preview [ARGS...]  (same as avatarbox basis|preview)\n");
    return 2;
}
