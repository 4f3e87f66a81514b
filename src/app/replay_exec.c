/* SPDX-License-Identifier: Apache-2.0 */
#include "app/replay_exec.h"
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "core/log.h"
#include "core/paths.h"

#define ACTIVE_ENV "AVATARBOX_REPLAY_ACTIVE"

int avb_replay_active(void)
{
    const char *a = getenv(ACTIVE_ENV);
    return a && !strcmp(a, "1");
}

int avb_replay_unpaced(void)
{
    const char *v = getenv("AVATARBOX_REPLAY_SPEED");
    if (!avb_replay_active() || !v || !*v) return 0;
    char *end;
    double x = strtod(v, &end);
    return *end == 0 && x == 0.0;
}

int avb_replay_exec(const char *capture, const char *speed, char **argv)
{
    if (avb_replay_active()) return 0;
    char self[PATH_MAX], lib[AVB_PATH_MAX], cap[PATH_MAX], found[AVB_PATH_MAX];
    enum avb_path_from from;
    /* an empty capture is the default capture, searched (core/paths.h) */
    if (avb_path_find(AVB_PATH_CAPTURE, capture, NULL, found, sizeof found, &from)) return -ENOENT;
    capture = found;
    if (access(capture, R_OK) != 0) {
        LOG_E("replay", "%s: %s%s", capture, strerror(errno),
              errno == ENOENT ? (from == AVB_FROM_ENV ? " (from AVATARBOX_DATA_DIR)" : " (make builds the default capture; or give --capture FILE)") : "");
        return -errno;
    }
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) { LOG_E("replay", "cannot find my own executable: %s", strerror(errno)); return -errno; }
    self[n] = 0;
    /* AVATARBOX_REPLAY_LIB, the install's lib/avatarbox, next to the binary, the checkout's build */
    if (avb_path_find(AVB_PATH_SHIM, NULL, NULL, lib, sizeof lib, &from)) return -ENOENT;
    if (access(lib, R_OK) != 0) {
        LOG_E("replay", "%s: %s (AVATARBOX_REPLAY_LIB)", lib, strerror(errno));
        return -ENOENT;
    }
    if (!realpath(capture, cap)) { LOG_E("replay", "%s: %s", capture, strerror(errno)); return -errno; }
    /* AVATARBOX_PRELOAD_FIRST (a sanitizer runtime), or else a preload already there, goes first */
    const char *pre = getenv("AVATARBOX_PRELOAD_FIRST");
    if (!pre || !*pre) pre = getenv("LD_PRELOAD");
    char list[PATH_MAX + AVB_PATH_MAX + 40];
    if (pre && *pre && snprintf(list, sizeof list, "%s %s", pre, lib) < (int)sizeof list) setenv("LD_PRELOAD", list, 1);
    else setenv("LD_PRELOAD", lib, 1);
    setenv("AVATARBOX_REPLAY", cap, 1);
    setenv(ACTIVE_ENV, "1", 1);
    if (speed) setenv("AVATARBOX_REPLAY_SPEED", speed, 0);
    LOG_D("replay", "re-executing over %s with %s", cap, lib);
    execv(self, argv);
    LOG_E("replay", "exec %s: %s", self, strerror(errno));
    return -errno;
}
