/* SPDX-License-Identifier: Apache-2.0 */
/* rt.c — mlockall + SCHED_FIFO with graceful refusal (rt.h). */
#include "core/rt.h"
#include "core/log.h"
#include <errno.h>
#include <sched.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/resource.h>

int avb_rt_enter(int prio)
{
    int result = 0;
    if (prio < 1 || prio > 99) {
        LOG_E("rt", "SCHED_FIFO priority %d outside 1..99", prio);
        return -EINVAL;
    }
    if (mlockall(MCL_CURRENT | MCL_FUTURE)) {
        int e = errno;
        result = -e;
        struct rlimit rl = { 0, 0 };
        getrlimit(RLIMIT_MEMLOCK, &rl);
        char lim[32];
        if (rl.rlim_cur == RLIM_INFINITY) snprintf(lim, sizeof lim, "unlimited");
        else snprintf(lim, sizeof lim, "%llu KiB", (unsigned long long)rl.rlim_cur / 1024);
        LOG_W("rt", "mlockall refused (%s; RLIMIT_MEMLOCK %s, the arena alone needs tens of MiB): pages may be "
              "swapped or faulted, going on; allow it with LimitMEMLOCK=infinity (systemd) or CAP_IPC_LOCK",
              strerror(e), lim);
    }
    struct sched_param sp = { .sched_priority = prio };
    if (sched_setscheduler(0, SCHED_FIFO, &sp)) {
        int e = errno;
        if (!result) result = -e;
        struct rlimit rl = { 0, 0 };
        getrlimit(RLIMIT_RTPRIO, &rl);
        LOG_W("rt", "SCHED_FIFO %d refused (%s; RLIMIT_RTPRIO %llu): running with the normal scheduler; allow it "
              "with LimitRTPRIO=%d (systemd) or CAP_SYS_NICE", prio, strerror(e),
              (unsigned long long)(rl.rlim_cur == RLIM_INFINITY ? 99 : rl.rlim_cur), prio);
    }
    if (!result) LOG_I("rt", "real-time: SCHED_FIFO %d, memory locked", prio);
    return result;
}

void avb_rt_leave(void)
{
    struct sched_param sp = { .sched_priority = 0 };
    sched_setscheduler(0, SCHED_OTHER, &sp);
    munlockall();
}
