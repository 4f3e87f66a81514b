/* SPDX-License-Identifier: Apache-2.0 */
/* sdnotify.h — the systemd notification protocol (sd_notify(3)), written directly: no libsystemd.
 *
 * Protocol: one AF_UNIX SOCK_DGRAM datagram per message to the socket named by $NOTIFY_SOCKET; the
 * payload is newline-separated KEY=VALUE lines ("READY=1\nSTATUS=streaming"). A name starting with
 * '@' is in the Linux abstract namespace: the '@' becomes a NUL byte and the address length counts
 * exactly the name (no trailing NUL). systemd exports $WATCHDOG_USEC (and $WATCHDOG_PID) when the
 * unit sets WatchdogSec=; the watchdog is ours only when WATCHDOG_PID is unset or is our PID, and
 * must then get "WATCHDOG=1" at least every WATCHDOG_USEC (we ping every half of it).
 *
 *   struct avb_sdn n;
 *   avb_sdn_open(&n);                       // reads the environment; a no-op object without it
 *   avb_sdn_send(&n, "READY=1\nSTATUS=streaming");
 *   if (n.watchdog_ns) ... ping every n.watchdog_ns / 2 with avb_sdn_send(&n, "WATCHDOG=1");
 *   avb_sdn_send(&n, "STOPPING=1");
 *   avb_sdn_close(&n);
 *
 * Threads: one object per process; send from one thread at a time (the processing thread).
 * Memory: none (the address lives in the struct; avb_sdn_sendf formats on the stack).
 * Errors: a manager that went away gives -ECONNREFUSED/-ENOENT from send; counted, logged once;
 * sending never blocks (MSG_DONTWAIT) so a stuck manager cannot stall the loop.
 * Limits: socket path at most 107 bytes (sun_path), messages at most AVB_SDN_MSG_MAX bytes. */
#ifndef AVB_SDNOTIFY_H
#define AVB_SDNOTIFY_H
#include <stdint.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/un.h>

#define AVB_SDN_MSG_MAX 512

struct avb_sdn {
    int fd;                    /* -1: no manager, every send is a no-op returning -ENOTCONN */
    struct sockaddr_un addr;
    socklen_t addr_len;
    uint64_t watchdog_ns;      /* WATCHDOG_USEC in ns when the watchdog is ours, 0 = no service watchdog */
    uint32_t sent, failed;     /* datagrams sent / refused */
};

/* From the environment ($NOTIFY_SOCKET, $WATCHDOG_USEC, $WATCHDOG_PID, our getpid()). Returns 0 with
 * a manager, -ENOENT without NOTIFY_SOCKET (n is then a no-op object), or -errno for a bad value or
 * a socket that cannot be made (logged, naming the variable; n is then a no-op object). */
int avb_sdn_open(struct avb_sdn *n);
/* The same from explicit values (tests): sock may be NULL, wd_usec/wd_pid NULL = unset. */
int avb_sdn_open_from(struct avb_sdn *n, const char *sock, const char *wd_usec, const char *wd_pid, pid_t self);
/* One datagram. 0, -ENOTCONN without a manager, or -errno of sendto (first failure logged). */
int avb_sdn_send(struct avb_sdn *n, const char *msg);
int avb_sdn_sendf(struct avb_sdn *n, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void avb_sdn_close(struct avb_sdn *n);
#endif
