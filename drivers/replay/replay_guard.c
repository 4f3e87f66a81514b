/* SPDX-License-Identifier: Apache-2.0 */
/* replay_guard.c — the streams' windows on the capture, and copies out of them that survive the
 * file shrinking under us.
 *
 * The iso payloads are read straight from the mapped capture. When another program truncates or
 * rewrites the file while it is replayed, the pages past the new end are gone and touching them
 * raises SIGBUS. rp_copy_guarded arms a per-thread jump buffer around the copy; the SIGBUS handler
 * jumps back when (and only when) this thread is inside a guarded copy, so the copy fails with
 * -EFAULT instead of killing the process. Any other SIGBUS goes to the handler that was installed
 * before ours (or the default action: the process dies as it would have). SA_NODEFER keeps SIGBUS
 * unblocked after the jump, so the jump buffer does not have to save the signal mask (no system
 * call per copy). */
#include <errno.h>
#include <setjmp.h>
#include <signal.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>
#include "replay/replay.h"
#include "core/log.h"

static __thread sigjmp_buf *volatile guard_jb; /* volatile: the stores around memcpy must stay */
static struct sigaction prev_bus;
static int installed;

static void on_sigbus(int sig, siginfo_t *si, void *uc)
{
    sigjmp_buf *jb = guard_jb;
    if (jb) {
        guard_jb = NULL;
        siglongjmp(*jb, 1);
    }
    if (prev_bus.sa_flags & SA_SIGINFO) {
        prev_bus.sa_sigaction(sig, si, uc);
    } else if (prev_bus.sa_handler != SIG_DFL && prev_bus.sa_handler != SIG_IGN) {
        prev_bus.sa_handler(sig);
    } else { /* the default action: restore it, the faulting access repeats and ends the process */
        signal(SIGBUS, SIG_DFL);
    }
}

void rp_guard_install(void)
{
    if (installed) return;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_sigaction = on_sigbus;
    sa.sa_flags = SA_SIGINFO | SA_NODEFER;
    sigemptyset(&sa.sa_mask);
    if (sigaction(SIGBUS, &sa, &prev_bus) == 0) installed = 1;
}

int rp_copy_guarded(void *dst, const void *src, size_t n)
{
    sigjmp_buf jb;
    if (sigsetjmp(jb, 0)) return -EFAULT;
    guard_jb = &jb;
    __atomic_signal_fence(__ATOMIC_SEQ_CST);
    memcpy(dst, src, n);
    __atomic_signal_fence(__ATOMIC_SEQ_CST);
    guard_jb = NULL;
    return 0;
}

const uint8_t *rp_window_at(struct rp_window *w, uint64_t off, uint32_t len)
{
    if (w->map && off >= w->off && off + len <= w->off + w->len) return w->map + (off - w->off);
    rp_window_drop(w);
    uint64_t page = (uint64_t)sysconf(_SC_PAGESIZE), base = off & ~(page - 1);
    size_t n = RP_WINDOW_BYTES > off + len - base ? RP_WINDOW_BYTES : (size_t)(off + len - base);
    if (base + n > rp.size && off + len <= rp.size) n = (size_t)(rp.size - base); /* not past the indexed end */
    void *m = mmap(NULL, n, PROT_READ, MAP_PRIVATE, rp.fd, (off_t)base);
    if (m == MAP_FAILED) {
        LOG_E("replay", "%s: mmap of %zu bytes at offset %llu: %s", rp.path, n, (unsigned long long)base, strerror(errno));
        return NULL;
    }
    madvise(m, n, MADV_SEQUENTIAL); /* a hint: read ahead */
    *w = (struct rp_window){ m, base, n };
    return w->map + (off - base);
}

void rp_window_drop(struct rp_window *w)
{
    if (w->map) munmap((void *)w->map, w->len);
    *w = (struct rp_window){ 0 };
}
