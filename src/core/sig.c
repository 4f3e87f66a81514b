/* SPDX-License-Identifier: Apache-2.0 */
/* sig.c — the stop flag and eventfd of sig.h. */
#include "core/sig.h"
#include "core/log.h"
#include <errno.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdint.h>
#include <string.h>
#include <sys/eventfd.h>
#include <unistd.h>

static atomic_int stop_flag;
static atomic_int last_signal;
static int event_fd = -1;

_Static_assert(ATOMIC_INT_LOCK_FREE == 2, "the signal handler needs a lock-free atomic int");

static void wake(void)
{
    if (event_fd >= 0) {
        uint64_t one = 1;
        ssize_t r = write(event_fd, &one, sizeof one);
        (void)r; /* EAGAIN only when the counter is near 2^64: already readable */
    }
}

static void on_signal(int sig)
{
    int saved = errno;
    if (atomic_load(&stop_flag)) { /* stop already pending: let the default action happen */
        signal(sig, SIG_DFL);
        raise(sig);
    } else {
        int none = 0;
        atomic_compare_exchange_strong(&last_signal, &none, sig); /* before the flag: readers see both */
        atomic_store(&stop_flag, 1);
        wake();
    }
    errno = saved;
}

int avb_sig_install(void)
{
    if (event_fd >= 0) return 0;
    int fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (fd < 0) {
        int e = errno;
        LOG_E("sig", "eventfd: %s", strerror(e));
        return -e;
    }
    event_fd = fd;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sa.sa_flags = SA_RESTART;
    sigemptyset(&sa.sa_mask);
    sigaddset(&sa.sa_mask, SIGINT); /* one handler at a time */
    sigaddset(&sa.sa_mask, SIGTERM);
    if (sigaction(SIGINT, &sa, NULL) || sigaction(SIGTERM, &sa, NULL)) {
        int e = errno;
        LOG_E("sig", "sigaction: %s", strerror(e));
        return -e;
    }
    if (atomic_load(&stop_flag)) wake(); /* a stop requested before install still wakes pollers */
    return 0;
}

bool avb_sig_stop_requested(void) { return atomic_load_explicit(&stop_flag, memory_order_acquire) != 0; }

int avb_sig_fd(void) { return event_fd; }

int avb_sig_last(void) { return atomic_load(&last_signal); }

void avb_sig_request_stop(void)
{
    if (!atomic_exchange(&stop_flag, 1)) wake();
}
