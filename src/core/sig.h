/* SPDX-License-Identifier: Apache-2.0 */
/* sig.h — orderly stop on SIGINT/SIGTERM for poll loops and plain loops.
 *
 *   avb_sig_install();
 *   struct pollfd p[2] = { { usb_fd, POLLIN }, { avb_sig_fd(), POLLIN } };
 *   while (!avb_sig_stop_requested()) { poll(p, 2, timeout); ... }
 *
 * The handler only does async-signal-safe things: it sets a lock-free atomic flag and writes to an
 * eventfd, which then stays readable for good (never read it: every thread polling it wakes, and
 * keeps waking, until it leaves its loop). A second SIGINT/SIGTERM while the stop is pending
 * (from a signal or from avb_sig_request_stop) restores the default action and re-raises it, so a
 * hung shutdown can still be killed with a second Ctrl-C. SA_RESTART is set (file I/O is not disturbed); poll, epoll_wait and
 * clock_nanosleep still return early with EINTR (Linux never restarts them).
 * Process-wide, installed once at start (before threads, so they inherit nothing special). */
#ifndef AVB_SIG_H
#define AVB_SIG_H
#include <stdbool.h>

/* 0 or -errno. Idempotent. */
int avb_sig_install(void);
bool avb_sig_stop_requested(void);
/* Readable once a stop was requested; -1 before avb_sig_install(). */
int avb_sig_fd(void);
/* The signal that requested the stop, 0 for none or avb_sig_request_stop(). */
int avb_sig_last(void);
/* The same stop from the program itself (run.max_frames reached, fatal device error). */
void avb_sig_request_stop(void);
#endif
