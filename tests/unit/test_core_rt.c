/* SPDX-License-Identifier: Apache-2.0 */
/* Real-time mode: applied when permitted, refused gracefully (warning, -EPERM/-ENOMEM) otherwise. */
#include "../support/test.h"
#include "core/log.h"
#include "core/rt.h"
#include <errno.h>
#include <sched.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

static int warnings;
static void count_warnings(void *ctx, int level, const char *line, int len)
{
    (void)ctx; (void)line; (void)len;
    if (level == AVB_LOG_WARN) warnings++;
}

TEST(enter_applies_or_refuses_gracefully)
{
    CHECK_EQ_INT(avb_rt_enter(0), -EINVAL);
    CHECK_EQ_INT(avb_rt_enter(100), -EINVAL);
    fflush(stdout);
    pid_t pid = fork(); /* in a child: the test process keeps its normal scheduling */
    if (pid == 0) {
        avb_log_set_sink(count_warnings, NULL);
        int r = avb_rt_enter(AVB_RT_DEFAULT_PRIO);
        int policy = sched_getscheduler(0);
        avb_rt_leave();
        if (r == 0) _exit(policy == SCHED_FIFO && warnings == 0 ? 10 : 1);
        if (r == -EPERM || r == -ENOMEM) _exit(warnings >= 1 ? 11 : 2);
        _exit(3);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    int code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    NOTE("avb_rt_enter here: %s", code == 10 ? "applied (SCHED_FIFO, locked)" : code == 11 ? "refused, warned" : "unexpected");
    CHECK(code == 10 || code == 11);
}

static char wlog[2048];
static void keep_warnings(void *ctx, int level, const char *line, int len)
{
    (void)ctx;
    size_t n = strlen(wlog);
    if (level == AVB_LOG_WARN && n + (size_t)len + 1 < sizeof wlog) memcpy(wlog + n, line, (size_t)len + 1);
}

/* In a child that is no longer root (nobody), with the given RLIMIT_RTPRIO / RLIMIT_MEMLOCK:
 * 10 applied (SCHED_FIFO), 11 refused with both hints and the normal scheduler kept, else a failure. */
static int unprivileged_child(rlim_t rtprio, rlim_t memlock)
{
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) {
        struct rlimit rp = { rtprio, rtprio }, ml = { memlock, memlock };
        if (setrlimit(RLIMIT_RTPRIO, &rp) || setrlimit(RLIMIT_MEMLOCK, &ml)) _exit(4);
        if (setgid(65534) || setuid(65534)) _exit(5); /* drops CAP_SYS_NICE and CAP_IPC_LOCK */
        avb_log_set_sink(keep_warnings, NULL);
        int r = avb_rt_enter(AVB_RT_DEFAULT_PRIO);
        int policy = sched_getscheduler(0);
        if (r == 0) _exit(policy == SCHED_FIFO && !wlog[0] ? 10 : 1);
        int hints = strstr(wlog, "LimitMEMLOCK=infinity") && strstr(wlog, "LimitRTPRIO=40") && strstr(wlog, "RLIMIT_RTPRIO 0");
        _exit(r == -ENOMEM && policy == SCHED_OTHER && hints ? 11 : 2);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST(unprivileged_without_limits_degrades_with_hints)
{
    if (geteuid() != 0) SKIP("not root: cannot drop to nobody with chosen limits");
#ifdef __SANITIZE_ADDRESS__
    /* mlockall of a process with ASan's terabytes of shadow mappings fails for other reasons than
     * the 64 KiB limit: what this checks is the kiosk build's behaviour. */
    SKIP("AddressSanitizer build: its shadow mappings change what mlockall reports");
#endif
    int code = unprivileged_child(0, 64 * 1024);
    NOTE("as nobody, RLIMIT_RTPRIO 0, RLIMIT_MEMLOCK 64 KiB: %s", code == 11 ? "refused, warned with the systemd limits to set" : "unexpected");
    CHECK_EQ_INT(code, 11);
}

TEST(unprivileged_with_unit_limits_gets_fifo)
{
    if (geteuid() != 0) SKIP("not root: cannot drop to nobody with chosen limits");
    /* what board/common/avatarbox.service gives a plain user: LimitRTPRIO=40, LimitMEMLOCK=infinity */
    int code = unprivileged_child(40, RLIM_INFINITY);
    if (code == 4) SKIP("the limits cannot be raised here (no CAP_SYS_RESOURCE: hard RLIMIT_RTPRIO/MEMLOCK stay low)");
    NOTE("as nobody, RLIMIT_RTPRIO 40, RLIMIT_MEMLOCK unlimited: %s", code == 10 ? "SCHED_FIFO 40, memory locked" : "unexpected");
    CHECK_EQ_INT(code, 10);
}

int main(void)
{
    RUN(enter_applies_or_refuses_gracefully);
    RUN(unprivileged_without_limits_degrades_with_hints);
    RUN(unprivileged_with_unit_limits_gets_fifo);
    return test_summary();
}
