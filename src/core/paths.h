/* SPDX-License-Identifier: Apache-2.0 */
/* paths.h — where avatarbox finds its data files, from any working directory, in a checkout or
 * installed. Every place that opens a data file asks here: the settings file, the models, the
 * blendshape basis, the default capture and the replay shim.
 *
 *   char p[AVB_PATH_MAX];
 *   if (avb_path_find(AVB_PATH_MODELS, settings->models, "lm68.bin", p, sizeof p)) return -ENOENT;
 *   lm_model_load(p, ...);
 *
 * Search order, the first that applies wins:
 *   1. given: a path from the command line (--config, --models, --capture, --basis, --set K=V) or,
 *      below it, from the settings file ([faces] models, [blend] basis, [run] capture). Used as it
 *      is, no search (relative = to the working directory); the loader names it when it fails.
 *   2. environment: AVATARBOX_CONFIG (the settings file), AVATARBOX_DATA_DIR (a folder laid out
 *      like the install's share/avatarbox: models/, basis/face.avbs, default-capture.pcap),
 *      AVATARBOX_REPLAY_LIB (the shim). Set = given: used as it is. AVATARBOX_DATA_DIR takes the
 *      place of the settings file's data paths (app/settings.c clears them when it is set).
 *   3. install: the data beside the running binary as `make install` / the package lays it out:
 *      PREFIX/share/avatarbox/{models,basis/face.avbs,default-capture.pcap} and
 *      PREFIX/lib/avatarbox/libusb-replay.so, where PREFIX/bin is the folder of the running binary
 *      (/proc/self/exe: the PREFIX it was installed with, and a DESTDIR or dpkg -x tree works as
 *      well), and AVB_SYSCONFDIR/avatarbox/avatarbox.conf (compiled in, /etc).
 *   4. checkout: the checkout this binary was built in (AVB_CHECKOUT_DIR, compiled in):
 *      config/avatarbox.conf, and the host build's (AVB_CHECKOUT_BUILD) models/, basis/face.avbs,
 *      default-capture.pcap; the shim next to the binary, then in AVB_CHECKOUT_BUILD.
 *   A binary that runs from inside its checkout (its executable is under AVB_CHECKOUT_DIR) looks
 *   in the checkout before the install location, so a development build never picks up an
 *   installed /etc/avatarbox/avatarbox.conf.
 * Levels 3 and 4 are searched (the first existing file wins); when none has it, the error names
 * every place looked in and how to provide the file.
 *
 * Threads: one at a time, at init (reads the environment and /proc/self/exe; a static table of
 * candidates, 16 KiB). Memory: the caller's buffer and that table; no allocation. Errors: 0, -ENOENT (nothing found, logged with every place), or
 * -ENAMETOOLONG (logged). Limits: AVB_PATH_MAX per path. */
#ifndef AVB_PATHS_H
#define AVB_PATHS_H
#include <stddef.h>

#define AVB_PATH_MAX 4096

enum avb_path_kind {
    AVB_PATH_CONFIG,  /* the settings file avatarbox.conf (leaf unused) */
    AVB_PATH_MODELS,  /* a model file in the models folder: leaf = its name (lm68.bin) */
    AVB_PATH_BASIS,   /* the blendshape basis face.avbs (leaf unused) */
    AVB_PATH_CAPTURE, /* the default capture default-capture.pcap (leaf unused) */
    AVB_PATH_SHIM,    /* the replay shim libusb-replay.so (leaf unused) */
    AVB_PATH_KINDS
};

/* Where a path came from (the search level). */
enum avb_path_from { AVB_FROM_GIVEN, AVB_FROM_ENV, AVB_FROM_INSTALL, AVB_FROM_CHECKOUT };

/* Resolves a data file of kind into out (cap bytes). given: the path from the command line or the
 * settings file (NULL or "" = none; for AVB_PATH_MODELS the models folder, leaf is joined to it).
 * from (may be NULL) receives the level it was found at. */
int avb_path_find(enum avb_path_kind kind, const char *given, const char *leaf, char *out, size_t cap,
                  enum avb_path_from *from);
/* Like avb_path_find without logging when nothing is found: -ENOENT, and places (when not NULL)
 * lists every place looked in ("A (install), B (checkout)"). For optional files (the settings
 * file: absent = the documented defaults). */
int avb_path_search(enum avb_path_kind kind, const char *given, const char *leaf, char *out, size_t cap,
                    enum avb_path_from *from, char *places, size_t places_cap);
/* "given", "environment", "install", "checkout". */
const char *avb_path_from_name(enum avb_path_from from);
/* The compiled-in checkout folder (AVB_CHECKOUT_DIR), its host build (AVB_CHECKOUT_BUILD) and the
 * system configuration folder. */
const char *avb_path_checkout_dir(void);
const char *avb_path_checkout_build(void);
const char *avb_path_sysconf_dir(void);
#endif
