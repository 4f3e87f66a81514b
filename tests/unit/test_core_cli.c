/* SPDX-License-Identifier: Apache-2.0 */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>
#include "../support/test.h"
#include "core/cli.h"

struct o { const char *out; int frames; float yaw; struct avb_cli_size size; int dump, render; };
static const struct avb_cli_opt tab[] = {
    AVB_CLI_STR(struct o, out, "--out"),
    AVB_CLI_INT(struct o, frames, "--frames", 1, 1000),
    AVB_CLI_FLOAT(struct o, yaw, "--yaw", -90, 90),
    AVB_CLI_SIZE(struct o, size, "--size", 32, 1024),
    AVB_CLI_SET(struct o, dump, "--dump", 1),
    AVB_CLI_SET(struct o, render, "--no-render", 0),
    { 0 },
};

/* Parses a NULL-ended argument list; the message on stderr, if any, goes to msg. */
static int run(struct o *v, char *msg, size_t cap, ...)
{
    char *argv[16] = { "x" };
    int argc = 1;
    va_list ap;
    va_start(ap, cap);
    for (char *a; argc < 15 && (a = va_arg(ap, char *));) argv[argc++] = a;
    va_end(ap);
    fflush(stderr);
    FILE *tmp = tmpfile();
    int saved = dup(2);
    dup2(fileno(tmp), 2);
    int r = avb_cli_parse("test", tab, v, argc, argv);
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    rewind(tmp);
    size_t n = fread(msg, 1, cap - 1, tmp);
    msg[n] = 0;
    fclose(tmp);
    return r;
}

TEST(parses_every_kind)
{
    struct o v = { .frames = 5, .render = 1 };
    char m[256];
    CHECK_EQ_INT(run(&v, m, sizeof m, "--out", "a.avi", "--frames", "12", "--yaw", "-12.5", "--size", "64x48",
                     "--dump", "--no-render", (char *)NULL), 0);
    CHECK(!strcmp(v.out, "a.avi"));
    CHECK_EQ_INT(v.frames, 12);
    CHECK(v.yaw == -12.5f);
    CHECK_EQ_INT(v.size.w, 64);
    CHECK_EQ_INT(v.size.h, 48);
    CHECK_EQ_INT(v.dump, 1);
    CHECK_EQ_INT(v.render, 0);
    CHECK_EQ_INT(m[0], 0);
}

TEST(bad_values_are_named_and_defaults_stay)
{
    static const char *const bad[][2] = { { "--frames", "abc" }, { "--frames", "12x" }, { "--frames", "" },
                                          { "--frames", "0" }, { "--frames", "1001" }, { "--yaw", "nan" },
                                          { "--yaw", "91" }, { "--size", "64" }, { "--size", "64x8" },
                                          { "--size", "x48" }, { "--size", "99999999999999999999x48" } };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        struct o v = { .frames = 5, .yaw = 1 };
        char m[256];
        CHECK_EQ_INT(run(&v, m, sizeof m, bad[i][0], bad[i][1], (char *)NULL), -EINVAL);
        char want[64];
        snprintf(want, sizeof want, "avatarbox test: %s '%s': expected", bad[i][0], bad[i][1]);
        CHECK(strstr(m, want) != NULL);
        CHECK_EQ_INT(v.frames, 5);
        CHECK(v.yaw == 1);
        CHECK_EQ_INT(v.size.w, 0);
    }
}

TEST(unknown_and_missing_values)
{
    struct o v = { 0 };
    char m[256];
    CHECK_EQ_INT(run(&v, m, sizeof m, "--bogus", (char *)NULL), -EINVAL);
    CHECK(strstr(m, "avatarbox test: unknown option '--bogus'") != NULL);
    CHECK_EQ_INT(run(&v, m, sizeof m, "--dump", "--frames", (char *)NULL), -EINVAL);
    CHECK(strstr(m, "avatarbox test: --frames needs a value") != NULL);
    CHECK_EQ_INT(v.dump, 1);
}

int main(void)
{
    RUN(parses_every_kind);
    RUN(bad_values_are_named_and_defaults_stay);
    RUN(unknown_and_missing_values);
    return test_summary();
}
