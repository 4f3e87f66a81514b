/* SPDX-License-Identifier: Apache-2.0 */
/* paths.c — the search of paths.h: given, environment, install (beside the binary), checkout. */
#include "core/paths.h"
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "core/log.h"

/* Set by src/core/module.mk for this file only (absolute folders of the build's own checkout). */
#ifndef AVB_CHECKOUT_DIR
#define AVB_CHECKOUT_DIR ""
#endif
#ifndef AVB_CHECKOUT_BUILD
#define AVB_CHECKOUT_BUILD ""
#endif
#ifndef AVB_SYSCONFDIR
#define AVB_SYSCONFDIR "/etc"
#endif

#define M "paths"
#define SHIM_NAME "libusb-replay.so"

struct kind {
    const char *what;     /* for messages */
    const char *env;      /* environment variable */
    int env_is_dir;       /* 1: the variable names the data folder, the file is under it */
    const char *data_sub; /* under a data folder (AVATARBOX_DATA_DIR, share/avatarbox, the build) */
    const char *hint;     /* how to provide it */
};

static const struct kind kinds[AVB_PATH_KINDS] = {
    [AVB_PATH_CONFIG] = { "settings file", "AVATARBOX_CONFIG", 0, NULL, "give --config FILE or set AVATARBOX_CONFIG" },
    [AVB_PATH_MODELS] = { "model", "AVATARBOX_DATA_DIR", 1, "models",
                          "run make (it converts the models), install the package, or give --models DIR / [faces] models / AVATARBOX_DATA_DIR" },
    [AVB_PATH_BASIS] = { "blendshape basis", "AVATARBOX_DATA_DIR", 1, "basis/face.avbs",
                         "run make (it makes the basis), install the package, or give --basis FILE / [blend] basis / AVATARBOX_DATA_DIR" },
    [AVB_PATH_CAPTURE] = { "default capture", "AVATARBOX_DATA_DIR", 1, "default-capture.pcap",
                           "run make (it makes the default capture), install the package, or give --capture FILE / [run] capture / AVATARBOX_DATA_DIR" },
    [AVB_PATH_SHIM] = { "replay shim", "AVATARBOX_REPLAY_LIB", 0, NULL,
                        "run make (it builds " SHIM_NAME "), install the package, or set AVATARBOX_REPLAY_LIB" },
};

static const char *const from_names[] = { "given", "environment", "install", "checkout" };

const char *avb_path_from_name(enum avb_path_from from)
{
    return (unsigned)from < sizeof from_names / sizeof from_names[0] ? from_names[from] : "?";
}

const char *avb_path_checkout_dir(void) { return AVB_CHECKOUT_DIR; }
const char *avb_path_sysconf_dir(void) { return AVB_SYSCONFDIR; }
const char *avb_path_checkout_build(void) { return AVB_CHECKOUT_BUILD; }

/* The folder of the running executable (no trailing slash); "" when unknown. */
static void exe_dir(char *buf, size_t cap)
{
    ssize_t n = readlink("/proc/self/exe", buf, cap - 1);
    if (n <= 0) { buf[0] = 0; return; }
    buf[n] = 0;
    char *slash = strrchr(buf, '/');
    if (slash) *slash = 0;
    else buf[0] = 0;
}

static int in_checkout(const char *bin)
{
    size_t n = strlen(AVB_CHECKOUT_DIR);
    return n > 1 && !strncmp(bin, AVB_CHECKOUT_DIR, n) && bin[n] == '/';
}

/* dir/sub[/leaf] into out; 0 or -ENAMETOOLONG. */
static int join(char *out, size_t cap, const char *dir, const char *sub, const char *leaf)
{
    int n = snprintf(out, cap, "%s%s%s%s%s", dir, sub ? "/" : "", sub ? sub : "", leaf ? "/" : "", leaf ? leaf : "");
    return n < 0 || (size_t)n >= cap ? -ENAMETOOLONG : 0;
}

/* The places of levels 3 and 4, in search order: n candidates with their level. */
struct place { char path[AVB_PATH_MAX]; enum avb_path_from from; };
#define MAX_PLACES 4

static int places_of(enum avb_path_kind kind, const char *leaf, struct place *p)
{
    char bin[AVB_PATH_MAX], prefix[AVB_PATH_MAX];
    exe_dir(bin, sizeof bin);
    memcpy(prefix, bin, strlen(bin) + 1); /* PREFIX of PREFIX/bin/avatarbox */
    char *up = strrchr(prefix, '/');
    if (up) *up = 0;
    const struct kind *k = &kinds[kind];
    struct place inst[2], co[2];
    int ni = 0, nc = 0;
    if (kind == AVB_PATH_CONFIG) {
        if (!join(inst[ni].path, sizeof inst[ni].path, AVB_SYSCONFDIR, "avatarbox", "avatarbox.conf")) ni++;
        if (AVB_CHECKOUT_DIR[0] && !join(co[nc].path, sizeof co[nc].path, AVB_CHECKOUT_DIR, "config", "avatarbox.conf")) nc++;
    } else if (kind == AVB_PATH_SHIM) {
        if (bin[0] && !join(inst[ni].path, sizeof inst[ni].path, prefix, "lib/avatarbox", SHIM_NAME)) ni++;
        if (bin[0] && !join(co[nc].path, sizeof co[nc].path, bin, NULL, SHIM_NAME)) nc++;
        if (AVB_CHECKOUT_BUILD[0] && !join(co[nc].path, sizeof co[nc].path, AVB_CHECKOUT_BUILD, NULL, SHIM_NAME) &&
            (nc == 0 || strcmp(co[0].path, co[nc].path)))
            nc++;
    } else {
        char share[AVB_PATH_MAX];
        if (bin[0] && !join(share, sizeof share, prefix, "share", "avatarbox") &&
            !join(inst[ni].path, sizeof inst[ni].path, share, k->data_sub, leaf))
            ni++;
        if (AVB_CHECKOUT_BUILD[0] && !join(co[nc].path, sizeof co[nc].path, AVB_CHECKOUT_BUILD, k->data_sub, leaf)) nc++;
    }
    for (int i = 0; i < ni; i++) inst[i].from = AVB_FROM_INSTALL;
    for (int i = 0; i < nc; i++) co[i].from = AVB_FROM_CHECKOUT;
    int n = 0, co_first = bin[0] && in_checkout(bin);
    for (int pass = 0; pass < 2; pass++) {
        int take_co = pass == 0 ? co_first : !co_first;
        const struct place *src = take_co ? co : inst;
        for (int i = 0; i < (take_co ? nc : ni); i++) p[n++] = src[i];
    }
    return n;
}

int avb_path_search(enum avb_path_kind kind, const char *given, const char *leaf, char *out, size_t cap,
                    enum avb_path_from *from, char *places, size_t places_cap)
{
    if ((unsigned)kind >= AVB_PATH_KINDS || !out || !cap) return -EINVAL;
    const struct kind *k = &kinds[kind];
    if (kind != AVB_PATH_MODELS) leaf = NULL;
    if (places && places_cap) places[0] = 0;
    enum avb_path_from f = AVB_FROM_GIVEN;
    const char *env = getenv(k->env);
    int r;
    if (given && *given) {
        r = join(out, cap, given, NULL, leaf);
    } else if (env && *env) {
        f = AVB_FROM_ENV;
        r = k->env_is_dir ? join(out, cap, env, k->data_sub, leaf) : join(out, cap, env, NULL, NULL);
    } else {
        static struct place p[MAX_PLACES]; /* init time only; 16 KiB kept off the stack */
        int n = places_of(kind, leaf, p);
        size_t used = 0;
        for (int i = 0; i < n; i++) {
            if (access(p[i].path, R_OK) == 0) {
                if (strlen(p[i].path) >= cap) {
                    LOG_E(M, "%s: the path is too long (limit %zu characters)", p[i].path, cap - 1);
                    return -ENAMETOOLONG;
                }
                memcpy(out, p[i].path, strlen(p[i].path) + 1);
                if (from) *from = p[i].from;
                LOG_D(M, "%s%s%s: %s (%s)", k->what, leaf ? " " : "", leaf ? leaf : "", out, avb_path_from_name(p[i].from));
                return 0;
            }
            if (places && used < places_cap) {
                int w = snprintf(places + used, places_cap - used, "%s%s (%s)", i ? ", " : "", p[i].path,
                                 avb_path_from_name(p[i].from));
                if (w > 0) used += (size_t)w;
            }
        }
        return -ENOENT;
    }
    if (r) {
        LOG_E(M, "%s%s%s: the path from %s is too long (limit %zu characters)", k->what, leaf ? " " : "", leaf ? leaf : "",
              f == AVB_FROM_ENV ? k->env : "the command line or the settings file", cap - 1);
        return r;
    }
    if (from) *from = f;
    LOG_D(M, "%s%s%s: %s (%s%s%s)", k->what, leaf ? " " : "", leaf ? leaf : "", out, avb_path_from_name(f),
          f == AVB_FROM_ENV ? " " : "", f == AVB_FROM_ENV ? k->env : "");
    return 0;
}

int avb_path_find(enum avb_path_kind kind, const char *given, const char *leaf, char *out, size_t cap,
                  enum avb_path_from *from)
{
    char places[3 * AVB_PATH_MAX + 64];
    int r = avb_path_search(kind, given, leaf, out, cap, from, places, sizeof places);
    if (r == -ENOENT) {
        const struct kind *k = &kinds[kind];
        LOG_E(M, "%s%s%s not found; looked in: %s; %s is not set. To fix: %s", k->what,
              kind == AVB_PATH_MODELS && leaf ? " " : "", kind == AVB_PATH_MODELS && leaf ? leaf : "",
              places[0] ? places : "(no place known)", k->env, k->hint);
    }
    return r;
}
