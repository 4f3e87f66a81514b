/* SPDX-License-Identifier: Apache-2.0 */
/* cmd_version.c — `avatarbox version`: what was built, for bug reports. */
#include <stdio.h>
#include "app/commands.h"
#include "board.h"

#ifndef AVB_VERSION
#define AVB_VERSION "0.1.0"
#endif

int cmd_version(int argc, char **argv)
{
    (void)argc; (void)argv;
    printf("avatarbox %s (board %s, %s build, %s, built %s)\n", AVB_VERSION, BOARD_NAME, AVB_BUILD_KIND,
#ifdef __aarch64__
           "aarch64",
#elif defined(__x86_64__)
           "x86_64",
#else
           "unknown-arch",
#endif
           __DATE__);
    return 0;
}
