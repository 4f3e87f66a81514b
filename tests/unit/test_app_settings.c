/* SPDX-License-Identifier: Apache-2.0 */
/* The avatarbox settings: schema, documented defaults, the shipped config file checked against the
 * schema both ways, cross-field rules, and the `avatarbox config` subcommand. */
#include "../support/test.h"
#include "../support/log_capture.h"
#include "app/commands.h"
#include "app/settings.h"
#include "core/log.h"
#include <errno.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#define SHIPPED "config/avatarbox.conf"


TEST(schema_and_documented_defaults)
{
    static struct avb_settings s;
    CHECK_EQ_INT(avb_config_check_schema(avb_settings_sections, avb_settings_nsections), 0);
    CHECK_EQ_INT(avb_settings_defaults(&s), 0);
    CHECK_EQ_INT(s.log.level, AVB_LOG_INFO);
    CHECK(!strcmp(s.kinect.serial, ""));
    CHECK_EQ_INT(s.kinect.index, 0);
    CHECK_EQ_INT(s.kinect.depth_format, AVB_DEPTH_11BIT);
    CHECK_EQ_INT(s.kinect.video_format, AVB_VIDEO_BAYER);
    CHECK_EQ_INT(s.kinect.transfers, 16);
    CHECK_EQ_INT(s.kinect.packets_per_transfer, 16);
    CHECK_EQ_INT(s.kinect.frame_slots, 4);
    CHECK_EQ_INT(s.kinect.damaged_frames, AVB_DAMAGED_MARK);
    CHECK_EQ_INT(s.kinect.led, 1);
    CHECK(!strcmp(s.run.capture, "")); /* "" = the default capture, searched (core/paths.h) */
    CHECK(!strcmp(s.faces.models, "") && !strcmp(s.blend.basis, ""));
    CHECK_EQ_INT(s.run.stats_interval_ms, 1000);
    CHECK_EQ_INT(s.run.max_frames, 0);
    CHECK(s.run.realtime == false);
}

TEST(shipped_file_matches_schema_both_ways_and_loads)
{
    static struct avb_settings a, b;
    if (access(SHIPPED, R_OK)) { CHECK(!"config/avatarbox.conf missing (run from the repository root)"); return; }
    capture_start();
    int doc = avb_config_check_documented(SHIPPED, avb_settings_sections, avb_settings_nsections);
    capture_stop();
    CHECK_EQ_INT(doc, 0);
    if (doc) NOTE("%s", logbuf);
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    CHECK_EQ_INT(avb_settings_load(&a, SHIPPED), 0);
    CHECK_EQ_INT(avb_settings_defaults(&b), 0);
    CHECK(memcmp(&a, &b, sizeof a) == 0); /* the shipped file states the defaults */
}

/* Copies the shipped file, dropping lines that contain `drop` and appending `extra`. */
static int edited_copy(const char *path, const char *drop, const char *extra)
{
    FILE *in = fopen(SHIPPED, "r"), *out = fopen(path, "w");
    char line[1100];
    if (!in || !out) { if (in) fclose(in); if (out) fclose(out); return -1; }
    while (fgets(line, sizeof line, in))
        if (!drop || !strstr(line, drop)) fputs(line, out);
    if (extra) fputs(extra, out);
    fclose(in);
    fclose(out);
    return 0;
}

TEST(documentation_check_can_fail)
{
    char path[64];
    snprintf(path, sizeof path, "/tmp/avb_settings_%d.conf", (int)getpid());
    CHECK_EQ_INT(edited_copy(path, "frame_slots = ", "[run]\n# an unknown key\nwobble = 3\n"), 0);
    capture_start();
    CHECK_EQ_INT(avb_config_check_documented(path, avb_settings_sections, avb_settings_nsections), -EINVAL);
    capture_stop();
    CHECK(strstr(logbuf, "[kinect] frame_slots is not documented") != NULL);
    CHECK(strstr(logbuf, "unknown key 'wobble' in [run]") != NULL);
    CHECK_EQ_INT(edited_copy(path, "# SCHED_FIFO", NULL), 0); /* realtime loses its comment */
    capture_start();
    CHECK_EQ_INT(avb_config_check_documented(path, avb_settings_sections, avb_settings_nsections), -EINVAL);
    capture_stop();
    CHECK(strstr(logbuf, "[run] realtime has no comment line above it") != NULL);
    unlink(path);
}

TEST(kinect_cross_field_rules)
{
    static struct avb_settings s;
    CHECK_EQ_INT(avb_settings_defaults(&s), 0);
    capture_start();
    CHECK_EQ_INT(avb_settings_set(&s, "kinect.packets_per_transfer=12"), -EINVAL);
    CHECK_EQ_INT(avb_settings_set(&s, "kinect.packets_per_transfer=16"), 0);
    CHECK_EQ_INT(avb_settings_set(&s, "kinect.transfers=64"), -EINVAL); /* 64 x 16 > 1000 */
    CHECK_EQ_INT(avb_settings_set(&s, "kinect.led=blink_red_yellow"), 0);
    CHECK_EQ_INT(avb_settings_set(&s, "kinect.depth_format=12bit"), -EINVAL);
    capture_stop();
    CHECK(strstr(logbuf, "packets_per_transfer = 12 is not a multiple of 8") != NULL);
    CHECK(strstr(logbuf, "64 x 16 exceeds 1000") != NULL);
    CHECK_EQ_INT(s.kinect.led, 6);
}

TEST(log_level_applies_unless_environment_overrides)
{
    static struct avb_settings s;
    int saved = avb_log_threshold;
    const char *env = getenv("AVATARBOX_LOG");
    char envcopy[32] = "";
    if (env) snprintf(envcopy, sizeof envcopy, "%s", env);
    CHECK_EQ_INT(avb_settings_defaults(&s), 0);
    CHECK_EQ_INT(avb_settings_set(&s, "log.level=debug"), 0);
    unsetenv("AVATARBOX_LOG");
    avb_log_set_level(AVB_LOG_WARN);
    avb_settings_apply_log(&s);
    CHECK_EQ_INT(avb_log_threshold, AVB_LOG_DEBUG);
    setenv("AVATARBOX_LOG", "error", 1);
    avb_log_set_level(AVB_LOG_WARN);
    avb_settings_apply_log(&s);
    CHECK_EQ_INT(avb_log_threshold, AVB_LOG_WARN);
    if (env) setenv("AVATARBOX_LOG", envcopy, 1); else unsetenv("AVATARBOX_LOG");
    avb_log_set_level(saved);
}

/* Runs cmd_config in a child with stdout and stderr in files; returns its exit status. */
static int run_cmd(char **argv, const char *out, const char *err)
{
    int argc = 0;
    while (argv[argc]) argc++;
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) {
        int o = open(out, O_WRONLY | O_CREAT | O_TRUNC, 0644), e = open(err, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(o, 1);
        dup2(e, 2);
        int r = cmd_config(argc, argv);
        fflush(stdout);
        _exit(r);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

static int file_contains(const char *path, const char *needle)
{
    static char buf[16384];
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    return strstr(buf, needle) != NULL;
}

TEST(config_subcommand)
{
    char out[64], err[64], bad[64];
    int pid = (int)getpid();
    snprintf(out, sizeof out, "/tmp/avb_cmd_out_%d", pid);
    snprintf(err, sizeof err, "/tmp/avb_cmd_err_%d", pid);
    snprintf(bad, sizeof bad, "/tmp/avb_cmd_bad_%d.conf", pid);
    char *defaults[] = { "config", "--defaults", NULL };
    CHECK_EQ_INT(run_cmd(defaults, out, err), 0);
    CHECK_EQ_INT(avb_config_check_documented(out, avb_settings_sections, avb_settings_nsections), 0);
    CHECK(file_contains(out, "\ntransfers = 16\n"));

    char *check_ok[] = { "config", "--check", SHIPPED, NULL };
    CHECK_EQ_INT(run_cmd(check_ok, out, err), 0);
    CHECK(file_contains(out, "config/avatarbox.conf: ok"));

    FILE *f = fopen(bad, "w");
    CHECK(f != NULL);
    if (!f) return;
    fputs("[kinect]\ntransfers = 0\nled = purple\n[run]\nrealtime = sometimes\n", f);
    fclose(f);
    char *check_bad[] = { "config", "--check", bad, NULL };
    CHECK_EQ_INT(run_cmd(check_bad, out, err), 1);
    char want[96];
    for (int line = 2; line <= 5; line += (line == 3 ? 2 : 1)) {
        snprintf(want, sizeof want, "%s:%d: ", bad, line);
        if (!file_contains(err, want)) { CHECK(!"bad line not reported by config --check"); NOTE("missing %s", want); }
    }

    char *show[] = { "config", "--config", SHIPPED, "--set", "kinect.transfers=8", "--set", "run.max_frames=300", NULL };
    CHECK_EQ_INT(run_cmd(show, out, err), 0);
    CHECK(file_contains(out, "\ntransfers = 8\n"));
    CHECK(file_contains(out, "\nmax_frames = 300\n"));
    char *show_bad[] = { "config", "--set", "kinect.nope=1", NULL };
    CHECK_EQ_INT(run_cmd(show_bad, out, err), 1);
    char *usage[] = { "config", "--frobnicate", NULL };
    CHECK_EQ_INT(run_cmd(usage, out, err), 2);
    unlink(out); unlink(err); unlink(bad);
}

int main(void)
{
    RUN(schema_and_documented_defaults);
    RUN(shipped_file_matches_schema_both_ways_and_loads);
    RUN(documentation_check_can_fail);
    RUN(kinect_cross_field_rules);
    RUN(log_level_applies_unless_environment_overrides);
    RUN(config_subcommand);
    return test_summary();
}
