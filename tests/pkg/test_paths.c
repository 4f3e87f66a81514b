/* SPDX-License-Identifier: Apache-2.0 */
/* test_paths.c — the search of core/paths.h with everything in scratch folders: core/paths.c is
 * compiled in here with AVB_CHECKOUT_DIR, AVB_CHECKOUT_BUILD and AVB_SYSCONFDIR under
 * PATHS_TEST_DIR (tests/pkg/module.mk). The binary copies itself to PATHS_TEST_DIR/prefix/bin (an
 * installed binary: the install location first) and into the scratch checkout (a development
 * binary: the checkout first) and runs each copy: given, environment, install, checkout, the error
 * naming every place in search order. */
#include "core/paths.c"
#include <sys/stat.h>
#include <sys/wait.h>
#include "../support/test.h"

#define D PATHS_TEST_DIR
static char logbuf[4096];
static void capture(void *ctx, int level, const char *line, int len)
{
    (void)ctx; (void)level;
    size_t n = strlen(logbuf);
    if (n + (size_t)len < sizeof logbuf) { memcpy(logbuf + n, line, (size_t)len); logbuf[n + (size_t)len] = 0; }
}

static int mkdirs(const char *path)
{
    char p[AVB_PATH_MAX];
    snprintf(p, sizeof p, "%s", path);
    for (char *s = p + 1; *s; s++)
        if (*s == '/') { *s = 0; mkdir(p, 0755); *s = '/'; }
    return mkdir(p, 0755) == 0 || errno == EEXIST ? 0 : -errno;
}
static void touch(const char *path)
{
    char dir[AVB_PATH_MAX];
    snprintf(dir, sizeof dir, "%s", path);
    *strrchr(dir, '/') = 0;
    mkdirs(dir);
    FILE *f = fopen(path, "w");
    if (f) { fputs("x\n", f); fclose(f); }
}
static int copy_self(const char *to)
{
    char self[AVB_PATH_MAX], dir[AVB_PATH_MAX], cmd[3 * AVB_PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) return -1;
    self[n] = 0;
    snprintf(dir, sizeof dir, "%s", to);
    *strrchr(dir, '/') = 0;
    mkdirs(dir);
    snprintf(cmd, sizeof cmd, "cp '%s' '%s'", self, to);
    return system(cmd);
}

static int where; /* 0: installed copy, 1: the copy inside the scratch checkout */
static const char *prefix(void) { return where ? D "/checkout/build" : D "/prefix"; } /* of PREFIX/bin or build/tests */

static int find(enum avb_path_kind k, const char *given, const char *leaf, char *out, enum avb_path_from *from)
{
    logbuf[0] = 0;
    avb_log_set_sink(capture, NULL);
    int r = avb_path_find(k, given, leaf, out, AVB_PATH_MAX, from);
    avb_log_set_sink(NULL, NULL);
    return r;
}

TEST(nothing_found_names_every_place_in_order)
{
    char out[AVB_PATH_MAX], inst[AVB_PATH_MAX], co[AVB_PATH_MAX];
    snprintf(inst, sizeof inst, "%s/share/avatarbox/models/lm68.bin (install)", prefix());
    snprintf(co, sizeof co, "%s/checkout/build/models/lm68.bin (checkout)", D);
    CHECK_EQ_INT(find(AVB_PATH_MODELS, NULL, "lm68.bin", out, NULL), -ENOENT);
    const char *a = strstr(logbuf, inst), *b = strstr(logbuf, co);
    CHECK(a && b);
    CHECK(where ? b < a : a < b);
    CHECK(strstr(logbuf, "AVATARBOX_DATA_DIR is not set"));
    CHECK(strstr(logbuf, "E paths: model lm68.bin not found; looked in: "));
    NOTE("%.*s", (int)strcspn(logbuf, "\n"), logbuf);
    char places[2 * AVB_PATH_MAX];
    CHECK_EQ_INT(avb_path_search(AVB_PATH_CONFIG, NULL, NULL, out, sizeof out, NULL, places, sizeof places), -ENOENT);
    CHECK(strstr(places, D "/etc/avatarbox/avatarbox.conf (install)") && strstr(places, D "/checkout/config/avatarbox.conf (checkout)"));
}

TEST(checkout_alone_is_found)
{
    char out[AVB_PATH_MAX];
    enum avb_path_from from = AVB_FROM_GIVEN;
    touch(D "/checkout/build/models/lm68.bin");
    touch(D "/checkout/build/default-capture.pcap");
    touch(D "/checkout/config/avatarbox.conf");
    CHECK_EQ_INT(find(AVB_PATH_MODELS, "", "lm68.bin", out, &from), 0);
    CHECK(!strcmp(out, D "/checkout/build/models/lm68.bin") && from == AVB_FROM_CHECKOUT);
    CHECK_EQ_INT(find(AVB_PATH_CAPTURE, NULL, NULL, out, &from), 0);
    CHECK(!strcmp(out, D "/checkout/build/default-capture.pcap"));
    CHECK_EQ_INT(find(AVB_PATH_CONFIG, NULL, NULL, out, &from), 0);
    CHECK(!strcmp(out, D "/checkout/config/avatarbox.conf") && from == AVB_FROM_CHECKOUT);
}

TEST(install_and_checkout_order_depends_on_where_the_binary_runs)
{
    char out[AVB_PATH_MAX], inst[AVB_PATH_MAX];
    enum avb_path_from from;
    snprintf(inst, sizeof inst, "%s/share/avatarbox/models/lm68.bin", prefix());
    touch(inst);
    touch(D "/etc/avatarbox/avatarbox.conf");
    CHECK_EQ_INT(find(AVB_PATH_MODELS, NULL, "lm68.bin", out, &from), 0);
    if (where) CHECK(!strcmp(out, D "/checkout/build/models/lm68.bin") && from == AVB_FROM_CHECKOUT);
    else CHECK(!strcmp(out, inst) && from == AVB_FROM_INSTALL);
    CHECK_EQ_INT(find(AVB_PATH_CONFIG, NULL, NULL, out, &from), 0);
    CHECK(!strcmp(out, where ? D "/checkout/config/avatarbox.conf" : D "/etc/avatarbox/avatarbox.conf"));
}

TEST(shim_install_then_next_to_the_binary_then_build)
{
    char out[AVB_PATH_MAX], want[AVB_PATH_MAX];
    enum avb_path_from from;
    touch(D "/checkout/build/libusb-replay.so");
    CHECK_EQ_INT(find(AVB_PATH_SHIM, NULL, NULL, out, &from), 0);
    CHECK(!strcmp(out, D "/checkout/build/libusb-replay.so") && from == AVB_FROM_CHECKOUT);
    snprintf(want, sizeof want, "%s/lib/avatarbox/libusb-replay.so", prefix());
    touch(want);
    CHECK_EQ_INT(find(AVB_PATH_SHIM, NULL, NULL, out, &from), 0);
    if (!where) CHECK(!strcmp(out, want) && from == AVB_FROM_INSTALL);
    else CHECK(!strcmp(out, D "/checkout/build/libusb-replay.so"));
}

TEST(given_and_environment_are_used_as_they_are)
{
    char out[AVB_PATH_MAX];
    enum avb_path_from from;
    CHECK_EQ_INT(find(AVB_PATH_MODELS, "rel/models", "lm68.bin", out, &from), 0); /* not checked: the loader names it */
    CHECK(!strcmp(out, "rel/models/lm68.bin") && from == AVB_FROM_GIVEN);
    setenv("AVATARBOX_DATA_DIR", "/nowhere/data", 1);
    CHECK_EQ_INT(find(AVB_PATH_BASIS, NULL, NULL, out, &from), 0);
    CHECK(!strcmp(out, "/nowhere/data/basis/face.avbs") && from == AVB_FROM_ENV);
    CHECK_EQ_INT(find(AVB_PATH_BASIS, "mine.avbs", NULL, out, &from), 0);
    CHECK(!strcmp(out, "mine.avbs") && from == AVB_FROM_GIVEN); /* the option before the environment */
    unsetenv("AVATARBOX_DATA_DIR");
    setenv("AVATARBOX_CONFIG", "/nowhere/a.conf", 1);
    CHECK_EQ_INT(find(AVB_PATH_CONFIG, NULL, NULL, out, &from), 0);
    CHECK(!strcmp(out, "/nowhere/a.conf") && from == AVB_FROM_ENV);
    unsetenv("AVATARBOX_CONFIG");
    char longp[AVB_PATH_MAX + 10];
    memset(longp, 'a', sizeof longp - 1);
    longp[sizeof longp - 1] = 0;
    CHECK_EQ_INT(find(AVB_PATH_CAPTURE, longp, NULL, out, &from), -ENAMETOOLONG);
    CHECK(strstr(logbuf, "too long"));
}

static int run_cases(void)
{
    RUN(nothing_found_names_every_place_in_order);
    RUN(checkout_alone_is_found);
    RUN(install_and_checkout_order_depends_on_where_the_binary_runs);
    RUN(shim_install_then_next_to_the_binary_then_build);
    RUN(given_and_environment_are_used_as_they_are);
    return test_summary();
}

int main(int argc, char **argv)
{
    unsetenv("AVATARBOX_DATA_DIR");
    unsetenv("AVATARBOX_CONFIG");
    unsetenv("AVATARBOX_REPLAY_LIB");
    if (argc == 2) { where = !strcmp(argv[1], "inside"); return run_cases(); }
    static const char *const copies[2] = { D "/prefix/bin/test_paths", D "/checkout/build/tests/test_paths" };
    static const char *const modes[2] = { "installed", "inside" };
    int bad = 0;
    for (int i = 0; i < 2; i++) {
        if (system("rm -rf '" D "'") != 0 || copy_self(copies[i]) != 0) {
            printf("not ok - paths_setup: cannot prepare %s\n", D);
            return 1;
        }
        printf("# %s copy: %s\n", modes[i], copies[i]);
        fflush(stdout);
        char cmd[AVB_PATH_MAX];
        snprintf(cmd, sizeof cmd, "'%s' %s", copies[i], modes[i]);
        int st = system(cmd);
        if (st != 0) bad = 1;
    }
    return bad;
}
