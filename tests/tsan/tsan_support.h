/* SPDX-License-Identifier: Apache-2.0 */
/* tsan_support.h — shared by the ThreadSanitizer tests (every tests/tsan test, built with -fsanitize=thread).
 *
 * Any TSAN report ends the process with status 66 (halt_on_error), which tests/run.sh counts as a
 * failure. tsan_expect_race() proves the detector works here: it re-runs this binary with a flag
 * that selects a deliberately broken variant and checks that TSAN stopped it with 66 and a
 * "data race" report. Element counts scale with AVB_TSAN_SCALE (default 1). */
#ifndef AVB_TSAN_SUPPORT_H
#define AVB_TSAN_SUPPORT_H
#include <fcntl.h>
#include <sched.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#if !defined(__SANITIZE_THREAD__)
#error "tests/tsan sources must be compiled with -fsanitize=thread (tests_tsan_CFLAGS)"
#endif

const char *__tsan_default_options(void);
const char *__tsan_default_options(void) { return "halt_on_error=1 exitcode=66 second_deadlock_stack=1"; }

static inline long tsan_scaled(long n)
{
    const char *s = getenv("AVB_TSAN_SCALE");
    double f = s ? atof(s) : 1.0;
    return f > 0 ? (long)(n * f) : n;
}

/* Runs `self flag` with stderr into a file; returns 1 when TSAN reported a data race (exit 66). */
static inline int tsan_expect_race(const char *self, const char *flag)
{
    char log[64];
    snprintf(log, sizeof log, "/tmp/avb_tsan_%d.log", (int)getpid());
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) {
        int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) { dup2(fd, 2); dup2(fd, 1); }
        alarm(120);
        execl(self, self, flag, (char *)NULL);
        _exit(127);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    char buf[8192];
    size_t n = 0;
    FILE *f = fopen(log, "r");
    if (f) { n = fread(buf, 1, sizeof buf - 1, f); fclose(f); }
    buf[n] = 0;
    unlink(log);
    int race = strstr(buf, "WARNING: ThreadSanitizer: data race") != NULL;
    NOTE("racy variant %s: exit status %d, data race reported: %s", flag, code, race ? "yes" : "no");
    return code == 66 && race;
}
#endif
