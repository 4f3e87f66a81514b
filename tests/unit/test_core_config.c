/* SPDX-License-Identifier: Apache-2.0 */
/* The schema-driven INI loader: syntax, every bad line reported, defaults, writer round trip,
 * documentation check, overrides, schema checks, and no allocation left behind. */
#include "../support/test.h"
#include "../support/alloc_count.h"
#include "core/config.h"
#include "../support/cfg_schema.h"
#include "core/log.h"
#include <errno.h>
#include <stdbool.h>
#include <signal.h>
#include <unistd.h>
#include "core/bytes.h"

struct misc { int count; };
struct all { struct misc misc; struct net net; };

static const struct avb_cfg_key misc_keys[] = {
    AVB_CFG_INT(struct misc, count, -10, 10, "-3", "a count"),
    { 0 },
};
static int validate_calls;
static int misc_validate(const void *p, const char *file)
{
    const struct misc *m = p;
    validate_calls++;
    if (m->count == 7) { LOG_E("config", "%s: [misc] count must not be 7", file); return -EINVAL; }
    return 0;
}
static const struct avb_cfg_section sections[] = {
    { "misc", misc_keys, offsetof(struct all, misc), "misc section", misc_validate },
    { "net", tcfg_net_keys, offsetof(struct all, net), "network section", NULL },
};
#define NSEC AVB_COUNTOF(sections)

/* Log capture: every message line appended to one buffer. */
static char logbuf[16384];
static size_t loglen;
static int nlog;
static void capture(void *ctx, int level, const char *line, int len)
{
    (void)ctx; (void)level;
    if (loglen + (size_t)len < sizeof logbuf) { memcpy(logbuf + loglen, line, (size_t)len); loglen += (size_t)len; logbuf[loglen] = 0; }
    nlog++;
}
static void capture_start(void) { loglen = 0; logbuf[0] = 0; nlog = 0; avb_log_set_sink(capture, NULL); }
static void capture_stop(void) { avb_log_set_sink(NULL, NULL); }

static char tmp_path[64];
static const char *write_tmp(const char *text)
{
    snprintf(tmp_path, sizeof tmp_path, "/tmp/avb_cfg_test_%d.conf", (int)getpid());
    FILE *f = fopen(tmp_path, "w");
    if (!f) return NULL;
    fputs(text, f);
    fclose(f);
    return tmp_path;
}

TEST(defaults_for_absent_keys)
{
    struct all a;
    memset(&a, 0x5a, sizeof a);
    const char *p = write_tmp("# nothing but a comment\n\n[net]\n");
    CHECK_EQ_INT(avb_config_load(p, sections, NSEC, &a), 0);
    CHECK_EQ_INT(a.net.port, 9000);
    CHECK_NEAR(a.net.gain, 0.5, 0);
    CHECK(a.net.on == true);
    CHECK(!strcmp(a.net.name, "box"));
    CHECK_EQ_INT(a.net.mode, 1);
    CHECK_EQ_INT(a.net.led, 1);
    CHECK_EQ_INT(a.misc.count, -3);
    unlink(p);
}

TEST(syntax_comments_whitespace_quotes)
{
    struct all a;
    const char *p = write_tmp(
        "; semicolon comment\n"
        "  # indented comment\n"
        "[ net ]   # section with inline comment\n"
        "port=0x1F90\n"
        "\tgain =  -0.25   ; inline comment\n"
        "on = OFF\n"
        "name = \"a #;\\\"b\"  # quoted keeps # ; and \\\"\n"
        "mode = fast\n"
        "led = blink\n"
        "[misc]\n"
        "count = +4\n"
        "[net]\n" /* a re-opened section is fine */
        "\n");
    validate_calls = 0;
    CHECK_EQ_INT(avb_config_load(p, sections, NSEC, &a), 0);
    CHECK_EQ_INT(a.net.port, 8080);
    CHECK_NEAR(a.net.gain, -0.25, 0);
    CHECK(a.net.on == false);
    CHECK(!strcmp(a.net.name, "a #;\"b"));
    CHECK_EQ_INT(a.net.mode, 0);
    CHECK_EQ_INT(a.net.led, 6);
    CHECK_EQ_INT(a.misc.count, 4);
    CHECK_EQ_INT(validate_calls, 1);
    unlink(p);
}

TEST(every_bad_line_is_reported_with_file_and_line)
{
    struct all a;
    char longline[1200];
    memset(longline, 'x', sizeof longline - 2);
    longline[sizeof longline - 2] = '\n';
    longline[sizeof longline - 1] = 0;
    char text[4096];
    snprintf(text, sizeof text,
             "orphan = 1\n"           /* 1 key outside a section */
             "[net]\n"                /* 2 */
             "port = 70000\n"         /* 3 out of range */
             "led = off\n"            /* 4 ok */
             "port = 81\n"            /* 5 duplicate, even though line 3 was bad */
             "gain = abc\n"           /* 6 not a number */
             "gain = 1\n"             /* 7 duplicate */
             "on = maybe\n"           /* 8 bad bool */
             "name = toolongname\n"   /* 9 string too long */
             "mode = medium\n"        /* 10 bad enum */
             "colour = red\n"         /* 11 unknown key */
             "just words\n"           /* 12 syntax */
             "led = \"green\n"        /* 13 unterminated quote */
             "[bogus]\n"              /* 14 unknown section */
             "whatever = 1\n"         /* 15 skipped: its section is already reported */
             "[misc] trailing\n"      /* 16 text after header */
             "[misc\n"                /* 17 missing ] */
             "%s"                     /* 18 line too long */
             "[misc]\n"               /* 19 */
             "count = 3\n"            /* 20 ok, applied */
             "count = 1.5\n"          /* 21 duplicate */
             "= 3\n",                 /* 22 missing key */
             longline);
    const char *p = write_tmp(text);
    static const int bad_lines[] = { 1, 3, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 16, 17, 18, 21, 22 };
    capture_start();
    int r = avb_config_load(p, sections, NSEC, &a);
    capture_stop();
    CHECK_EQ_INT(r, -EINVAL);
    CHECK_EQ_INT(nlog, (int)AVB_COUNTOF(bad_lines));
    for (size_t i = 0; i < AVB_COUNTOF(bad_lines); i++) {
        char want[96];
        snprintf(want, sizeof want, "%s:%d: ", p, bad_lines[i]);
        if (!strstr(logbuf, want)) { CHECK(!"a bad line was not reported"); NOTE("missing %s", want); }
    }
    CHECK(strstr(logbuf, "70000 is out of range 1..65535") != NULL);
    CHECK(strstr(logbuf, "duplicate key [net] port (first set on line 3)") != NULL);
    CHECK(strstr(logbuf, "'medium' is not one of fast|slow") != NULL);
    CHECK(strstr(logbuf, "unknown section [bogus]") != NULL);
    CHECK(strstr(logbuf, "longer than the limit of 7") != NULL);
    CHECK(strstr(logbuf, ":15:") == NULL);
    CHECK_EQ_INT(a.net.led, 0);     /* good lines were applied */
    CHECK_EQ_INT(a.net.port, 9000); /* bad values leave the default */
    CHECK_EQ_INT(a.misc.count, 3);
    CHECK(!strcmp(a.net.name, "box")); /* bad value left the default */
    if (nlog != (int)AVB_COUNTOF(bad_lines)) NOTE("log:\n%s", logbuf);
    unlink(p);
}

TEST(missing_file_and_validate_hook)
{
    struct all a;
    capture_start();
    CHECK_EQ_INT(avb_config_load("/nonexistent/avb.conf", sections, NSEC, &a), -ENOENT);
    CHECK(strstr(logbuf, "/nonexistent/avb.conf: cannot open") != NULL);
    const char *p = write_tmp("[misc]\ncount = 7\n");
    CHECK_EQ_INT(avb_config_load(p, sections, NSEC, &a), -EINVAL);
    capture_stop();
    CHECK(strstr(logbuf, "[misc] count must not be 7") != NULL);
    unlink(p);
}

TEST(writer_round_trips_and_is_documented)
{
    struct all a, b;
    CHECK_EQ_INT(avb_config_defaults(sections, NSEC, &a), 0);
    a.net.port = 1234; a.net.gain = 0.1; a.net.on = false; strcpy(a.net.name, " a#\"\\"); a.net.mode = 0;
    a.net.led = 6; a.misc.count = -10;
    snprintf(tmp_path, sizeof tmp_path, "/tmp/avb_cfg_test_%d.conf", (int)getpid());
    FILE *f = fopen(tmp_path, "w");
    CHECK(f != NULL);
    if (!f) return;
    CHECK_EQ_INT(avb_config_write(f, sections, NSEC, &a), 0);
    fclose(f);
    memset(&b, 0, sizeof b);
    CHECK_EQ_INT(avb_config_load(tmp_path, sections, NSEC, &b), 0);
    CHECK_EQ_INT(b.net.port, 1234);
    CHECK(b.net.gain == 0.1);
    CHECK(b.net.on == false);
    CHECK(!strcmp(b.net.name, " a#\"\\"));
    CHECK_EQ_INT(b.net.mode, 0);
    CHECK_EQ_INT(b.net.led, 6);
    CHECK_EQ_INT(b.misc.count, -10);
    CHECK_EQ_INT(avb_config_check_documented(tmp_path, sections, NSEC), 0);
    unlink(tmp_path);
}

TEST(documentation_check_finds_each_problem)
{
    const char *p = write_tmp(
        "[misc]\n"
        "# a count\n"
        "count = 1\n"
        "[net]\n"
        "port = 1\n"          /* 5: no comment above */
        "# gain\n"
        "gain = 9\n"          /* 7: out of range */
        "# what\n"
        "what = 1\n");        /* 9: unknown key; on, name, mode, led absent */
    capture_start();
    CHECK_EQ_INT(avb_config_check_documented(p, sections, NSEC), -EINVAL);
    capture_stop();
    CHECK(strstr(logbuf, ":5: [net] port has no comment line above it") != NULL);
    CHECK(strstr(logbuf, ":7: [net] gain = 9: 9 is out of range") != NULL);
    CHECK(strstr(logbuf, ":9: unknown key 'what' in [net]") != NULL);
    CHECK(strstr(logbuf, "[net] led is not documented in this file") != NULL);
    CHECK_EQ_INT(nlog, 3 + 4);
    unlink(p);
}

TEST(overrides)
{
    struct all a;
    CHECK_EQ_INT(avb_config_defaults(sections, NSEC, &a), 0);
    CHECK_EQ_INT(avb_config_set("net.port=42", NULL, sections, NSEC, &a), 0);
    CHECK_EQ_INT(a.net.port, 42);
    CHECK_EQ_INT(avb_config_set(" net.name = \"x y\" ", NULL, sections, NSEC, &a), 0);
    CHECK(!strcmp(a.net.name, "x y"));
    capture_start();
    CHECK_EQ_INT(avb_config_set("net.port=0", "--set", sections, NSEC, &a), -EINVAL);
    CHECK_EQ_INT(avb_config_set("port=5", "--set", sections, NSEC, &a), -EINVAL);
    CHECK_EQ_INT(avb_config_set("nope.port=5", "--set", sections, NSEC, &a), -EINVAL);
    CHECK_EQ_INT(avb_config_set("misc.count=7", "--set", sections, NSEC, &a), -EINVAL); /* validate hook */
    CHECK_EQ_INT(avb_config_set("net.gain=nan", "--set", sections, NSEC, &a), -EINVAL);
    CHECK_EQ_INT(avb_config_set("net.gain=1e999", "--set", sections, NSEC, &a), -EINVAL);
    CHECK_EQ_INT(avb_config_set("net.port=12abc", "--set", sections, NSEC, &a), -EINVAL);
    CHECK_EQ_INT(avb_config_set("net.port=99999999999999999999", "--set", sections, NSEC, &a), -EINVAL);
    capture_stop();
    CHECK_EQ_INT(a.net.port, 42);
    CHECK_NEAR(a.net.gain, 0.5, 0);
    CHECK_EQ_INT(nlog, 8);
}

struct bad { int x; double d; int e; };
static const char *const no_names[] = { NULL };
static const struct avb_cfg_key bad_default[] = { AVB_CFG_INT(struct bad, x, 0, 10, "11", "x"), { 0 } };
static const struct avb_cfg_key bad_range[] = { AVB_CFG_DOUBLE(struct bad, d, 5, 1, "3", "d"), { 0 } };
static const struct avb_cfg_key bad_enum[] = { AVB_CFG_ENUM(struct bad, e, no_names, NULL, "a", "e"), { 0 } };
static const struct avb_cfg_key dup_key[] = { AVB_CFG_INT(struct bad, x, 0, 10, "1", "x"), AVB_CFG_INT(struct bad, x, 0, 10, "1", "x"), { 0 } };

TEST(schema_errors_are_caught)
{
    struct bad b;
    const struct avb_cfg_section s1[] = { { "b", bad_default, 0, "", NULL } }, s2[] = { { "b", bad_range, 0, "", NULL } },
                                 s3[] = { { "b", bad_enum, 0, "", NULL } }, s4[] = { { "b", dup_key, 0, "", NULL } },
                                 s5[] = { { "b", misc_keys, 0, "", NULL }, { "b", misc_keys, 0, "", NULL } };
    capture_start();
    CHECK_EQ_INT(avb_config_check_schema(s1, 1), -EINVAL);
    CHECK_EQ_INT(avb_config_defaults(s1, 1, &b), -EINVAL);
    CHECK_EQ_INT(avb_config_check_schema(s2, 1), -EINVAL);
    CHECK_EQ_INT(avb_config_check_schema(s3, 1), -EINVAL);
    CHECK_EQ_INT(avb_config_check_schema(s4, 1), -EINVAL);
    CHECK_EQ_INT(avb_config_check_schema(s5, 2), -EINVAL);
    capture_stop();
    CHECK(strstr(logbuf, "schema: [b] x: 11 is out of range 0..10") != NULL);
    CHECK_EQ_INT(avb_config_check_schema(sections, NSEC), 0);
}

TEST(load_leaves_no_allocation_behind)
{
    struct all a;
    const char *p = write_tmp("[net]\nport = 5\nname = abc\n");
    alloc_count_arm();
    int r = avb_config_load(p, sections, NSEC, &a);
    alloc_count_disarm();
    struct alloc_counts c;
    alloc_count_get(&c);
    CHECK_EQ_INT(r, 0);
    NOTE("load: %ld allocation calls, %ld frees (stdio's FILE and buffer)", alloc_count_allocations(), c.free);
    CHECK_EQ_INT(alloc_count_allocations(), c.free); /* everything allocated was released */
    CHECK_EQ_INT(a.net.port, 5);
    unlink(p);
}

/* Hostile files: a device without newlines ends at the size cap (an alarm turns a hang into a
 * failure), a NUL byte, a byte order mark, a directory and an oversized file each get their own
 * message naming the file. */
static void on_alarm(int sig) { (void)sig; static const char m[] = "not ok - hostile_files: config load hangs\n"; write(1, m, sizeof m - 1); _exit(1); }
TEST(hostile_files)
{
    struct all a;
    signal(SIGALRM, on_alarm);
    alarm(20);
    capture_start();
    CHECK_EQ_INT(avb_config_load("/dev/zero", sections, NSEC, &a), -EINVAL);
    capture_stop();
    alarm(0);
    CHECK(strstr(logbuf, "/dev/zero:1: NUL byte at column 1") != NULL);
    CHECK(strstr(logbuf, "/dev/zero:1: stopped reading after 1048576 bytes") != NULL);
    if (!strstr(logbuf, "stopped reading")) NOTE("log:\n%s", logbuf);

    static const char nul[] = "[net]\nport = 5\npo\0rt = 6\n";
    snprintf(tmp_path, sizeof tmp_path, "/tmp/avb_cfg_test_%d.conf", (int)getpid());
    FILE *f = fopen(tmp_path, "w");
    fwrite(nul, 1, sizeof nul - 1, f);
    fclose(f);
    capture_start();
    CHECK_EQ_INT(avb_config_load(tmp_path, sections, NSEC, &a), -EINVAL);
    capture_stop();
    char want[128];
    snprintf(want, sizeof want, "%s:3: NUL byte at column 3", tmp_path);
    CHECK(strstr(logbuf, want) != NULL);
    CHECK(strstr(logbuf, "longer than") == NULL);
    CHECK_EQ_INT(nlog, 1);

    const char *p = write_tmp("\xEF\xBB\xBF[net]\nport = 7\n");
    capture_start();
    CHECK_EQ_INT(avb_config_load(p, sections, NSEC, &a), 0);
    capture_stop();
    CHECK_EQ_INT(a.net.port, 7);
    CHECK_EQ_INT(nlog, 0);

    capture_start();
    CHECK_EQ_INT(avb_config_load("/tmp", sections, NSEC, &a), -EISDIR);
    capture_stop();
    CHECK(strstr(logbuf, "/tmp: is a directory") != NULL);

    f = fopen(p, "w");
    fputs("[net]\n", f);
    for (int i = 0; i < 70000; i++) fputs("# padding comment\n", f);
    fclose(f);
    capture_start();
    CHECK_EQ_INT(avb_config_load(p, sections, NSEC, &a), -EFBIG);
    capture_stop();
    CHECK(strstr(logbuf, "larger than the limit of 1048576 bytes") != NULL);
    unlink(p);
}

int main(void)
{
    RUN(defaults_for_absent_keys);
    RUN(syntax_comments_whitespace_quotes);
    RUN(every_bad_line_is_reported_with_file_and_line);
    RUN(missing_file_and_validate_hook);
    RUN(writer_round_trips_and_is_documented);
    RUN(documentation_check_finds_each_problem);
    RUN(overrides);
    RUN(schema_errors_are_caught);
    RUN(load_leaves_no_allocation_behind);
    RUN(hostile_files);
    return test_summary();
}
