/* SPDX-License-Identifier: Apache-2.0 */
/* cmd_version.c — `avatarbox version [--config FILE]`: what was built and what it runs with, for bug
 * reports, in five lines:
 *
 *   avatarbox 0.1.0 (board linux-pc, host build, x86_64, built Dec 18 2026)
 *   commands: run dump record faces version config synth basis preview display
 *   backends: usb libusb 1.0.26.11724; gpio libgpiod 1.6 (library 1.6.3); opencv 4.6.0
 *   models (config/avatarbox.conf): build/models/lm68.bin v2 crc32 2d2af812 (31.7 MiB); ...; basis ...
 *   build: gcc 12.2.0, OPT -O2, C11, no sanitizers
 *
 * Commands are those of this build (a kiosk build has the KIOSK ones of commands.def). Backends are
 * the libraries' run-time versions; a kiosk build has no OpenCV ("opencv none"). Models are the
 * files the settings name (faces.models, blend.basis; the config file as for `run`), each with the
 * format version and the CRC-32 its header stores (the checksum the loader verifies), or
 * "absent"/"not a model" — read from the header only, so the 100 MB model costs nothing. OPT is
 * the build's optimisation and instrumentation flags (the Makefile's OPT, passed by src/app/module.mk). */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include "app/commands.h"
#include "app/settings.h"
#include "board.h"
#include "core/bytes.h"
#include "core/paths.h"
#include "out/gpio.h"
#include "usb/usb.h"
#ifndef AVB_KIOSK
#include "input/input.h"
#endif

#ifndef AVB_VERSION
#define AVB_VERSION "0.1.0"
#endif
#ifndef AVB_BUILD_OPT
#define AVB_BUILD_OPT "unknown"
#endif

#if defined(__clang__)
#define VER_COMPILER "clang " __clang_version__
#elif defined(__GNUC__)
#define VER_COMPILER "gcc " __VERSION__
#else
#define VER_COMPILER "unknown compiler"
#endif

#if defined(__SANITIZE_ADDRESS__)
#define VER_SANITIZERS "address sanitizer"
#elif defined(__SANITIZE_THREAD__)
#define VER_SANITIZERS "thread sanitizer"
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VER_SANITIZERS "address sanitizer"
#elif __has_feature(thread_sanitizer)
#define VER_SANITIZERS "thread sanitizer"
#endif
#endif
#ifndef VER_SANITIZERS
#define VER_SANITIZERS "no sanitizers"
#endif

/* The commands of this build, in commands.def order. */
#define VER_IN_KIOSK 1
#ifdef AVB_KIOSK
#define VER_IN_HOST 0
#else
#define VER_IN_HOST 1
#endif
static const struct { const char *name; int in_build; } ver_commands[] = {
#define CMD(name, fn, scope, help) { #name, VER_IN_##scope },
#include "app/commands.def"
#undef CMD
};

/* Where each model format keeps its magic, version and stored CRC-32 (the blob headers:
 * landmarks/lm_blob.h, detect/det_blob.h, detect/hog_blob.h, blend/blend_basis.h). */
struct ver_format {
    const char *magic;
    unsigned magic_len, version_off, version_bytes, crc_off;
};
static const struct ver_format ver_lm = { "AVBLM68\n", 8, 8, 4, 20 };   /* lm_blob_header */
static const struct ver_format ver_det = { "AVFC", 4, 4, 4, 60 };       /* DET_H_CRC = word 15 */
static const struct ver_format ver_hog = { "AVHG", 4, 4, 4, 76 };       /* HOG_H_CRC = word 19 */
static const struct ver_format ver_basis = { "AVBS", 4, 4, 2, 20 };     /* u16 version, u32 crc32 at 20 */

static int model_line(char *buf, size_t len, const char *path, const struct ver_format *fm)
{
    struct stat st;
    if (stat(path, &st) != 0) return snprintf(buf, len, "%s absent", path);
    uint8_t h[80];
    FILE *f = fopen(path, "rb");
    size_t n = f ? fread(h, 1, sizeof h, f) : 0;
    if (f) fclose(f);
    if (n < fm->crc_off + 4 || memcmp(h, fm->magic, fm->magic_len) != 0)
        return snprintf(buf, len, "%s not a model of this format (%s)", path, f ? "wrong magic or short" : strerror(errno));
    unsigned v = fm->version_bytes == 2 ? avb_le16(h + fm->version_off) : avb_le32(h + fm->version_off);
    double kib = st.st_size / 1024.0;
    return snprintf(buf, len, "%s v%u crc32 %08x (%.*f %s)", path, v, (unsigned)avb_le32(h + fm->crc_off),
                    kib >= 1024 ? 1 : 0, kib >= 1024 ? kib / 1024 : kib, kib >= 1024 ? "MiB" : "KiB");
}

static void usage(FILE *f)
{
    fprintf(f, "usage: avatarbox version [--config FILE]\n"
               "Prints the build configuration in five lines: the version, board, build kind (host or kiosk),\n"
               "architecture and date; the commands of this build; the backends (usb: libusb's run-time\n"
               "version; gpio: the libgpiod backend and library version, or none; opencv: its version, none\n"
               "in a kiosk build); the models the settings name (faces.models, blend.basis; --config as for\n"
               "run) with format version, stored CRC-32 and size, or absent; the compiler and build flags.\n");
}

int cmd_version(int argc, char **argv)
{
    const char *config = avb_settings_default_path();
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) { usage(stdout); return 0; }
        if (!strcmp(argv[i], "--config") && i + 1 < argc) { config = argv[++i]; continue; }
        usage(stderr);
        return 2;
    }
    printf("avatarbox %s (board %s, %s build, %s, built %s)\n", AVB_VERSION, BOARD_NAME, AVB_BUILD_KIND,
#ifdef __aarch64__
           "aarch64",
#elif defined(__x86_64__)
           "x86_64",
#else
           "unknown-arch",
#endif
           __DATE__);
    printf("commands:");
    for (size_t i = 0; i < sizeof ver_commands / sizeof ver_commands[0]; i++)
        if (ver_commands[i].in_build) printf(" %s", ver_commands[i].name);
    printf("\n");

    char usb[64];
    usb_backend_version(usb, sizeof usb);
    const char *gv = gpio_lib_version();
    printf("backends: usb %s; gpio %s%s%s%s; opencv %s\n", usb, gpio_ops_gpiod.name, gv ? " (library " : "", gv ? gv : "",
           gv ? ")" : "",
#ifdef AVB_KIOSK
           "none (kiosk build)"
#else
           inp_backend_version()
#endif
    );

    /* the settings as `run` reads them; a file that does not load leaves the defaults (the error is
     * on stderr, the version lines still come) */
    static struct avb_settings s;
    int loaded = avb_settings_load(&s, config) == 0;
    if (!loaded && avb_settings_defaults(&s) != 0) return 1;
    static const struct { const char *name; const struct ver_format *fm; } models[] = {
        { FACES_LM_MODEL, &ver_lm }, { FACES_HOG_MODEL, &ver_hog }, { FACES_DET_MODEL, &ver_det },
    };
    printf("models (%s%s):", loaded ? config : "the defaults: not read: ", loaded ? "" : config);
    char path[FACES_MODELS_MAX + 32], line[FACES_MODELS_MAX + 96];
    for (size_t i = 0; i < sizeof models / sizeof models[0]; i++) {
        if (faces_model_path(&s.faces, models[i].name, path, sizeof path) != 0) continue;
        model_line(line, sizeof line, path, models[i].fm);
        printf(" %s;", line);
    }
    char basis[AVB_PATH_MAX];
    if (avb_path_search(AVB_PATH_BASIS, s.blend.basis, NULL, basis, sizeof basis, NULL, NULL, 0) != 0)
        snprintf(basis, sizeof basis, "%s", s.blend.basis[0] ? s.blend.basis : "face.avbs");
    model_line(line, sizeof line, basis, &ver_basis);
    printf(" basis %s\n", line);
    printf("build: %s, OPT %s, C%ld, %s\n", VER_COMPILER, AVB_BUILD_OPT, (__STDC_VERSION__ / 100) % 100, VER_SANITIZERS);
    return 0;
}
