/* SPDX-License-Identifier: Apache-2.0 */
/* shim_exec.h — runs the calling test binary again under the USB replay shim.
 *
 *   skip_reason = test_exec_under_shim(argv, "KIN_TAP_CHILD");
 *
 * The first time (env marker unset) it sets the marker and LD_PRELOAD to the absolute path of
 * build/libusb-replay.so ($RP_SHIM overrides) and execs /proc/self/exe with the same argv; it
 * returns only when that is impossible, with a reason to skip ("... not built"). In the child (marker
 * set) it returns NULL at once. The test then writes its own captures and sets AVATARBOX_REPLAY.
 * $AVATARBOX_PRELOAD_FIRST (the sanitizer runtime: make check-sanitize), or else a preload already
 * set, goes first in LD_PRELOAD, the shim after it. */
#ifndef AVB_TEST_SHIM_EXEC_H
#define AVB_TEST_SHIM_EXEC_H
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

static inline const char *test_exec_under_shim(char **argv, const char *marker)
{
    if (getenv(marker)) return NULL;
    const char *shim = getenv("RP_SHIM") ? getenv("RP_SHIM") : "build/libusb-replay.so";
    char abs[PATH_MAX];
    if (access(shim, R_OK) == 0 && realpath(shim, abs)) {
        setenv(marker, "1", 1);
        const char *pre = getenv("AVATARBOX_PRELOAD_FIRST");
        if (!pre || !*pre) pre = getenv("LD_PRELOAD");
        static char list[2 * PATH_MAX + 2];
        if (pre && *pre && snprintf(list, sizeof list, "%s %s", pre, abs) < (int)sizeof list) setenv("LD_PRELOAD", list, 1);
        else setenv("LD_PRELOAD", abs, 1);
        execv("/proc/self/exe", argv);
    }
    return "build/libusb-replay.so not built";
}
#endif
