/* SPDX-License-Identifier: Apache-2.0 */
/* sdnotify.c — sd_notify datagrams without libsystemd (sdnotify.h). */
#include "core/sdnotify.h"
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stddef.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "core/log.h"

#define M "sdnotify"

static void none(struct avb_sdn *n)
{
    memset(n, 0, sizeof *n);
    n->fd = -1;
}

/* A decimal without sign, spaces or trailing junk; -EINVAL otherwise. */
static int parse_u64(const char *s, unsigned long long *out)
{
    if (!s || *s < '0' || *s > '9') return -EINVAL;
    char *e;
    errno = 0;
    unsigned long long v = strtoull(s, &e, 10);
    if (errno || *e) return -EINVAL;
    *out = v;
    return 0;
}

int avb_sdn_open_from(struct avb_sdn *n, const char *sock, const char *wd_usec, const char *wd_pid, pid_t self)
{
    none(n);
    if (!sock || !*sock) return -ENOENT;
    size_t len = strlen(sock);
    if ((sock[0] != '/' && sock[0] != '@') || len >= sizeof n->addr.sun_path) {
        LOG_E(M, "NOTIFY_SOCKET '%s': neither an absolute path nor an @abstract name of at most %zu bytes", sock,
              sizeof n->addr.sun_path - 1);
        return -EINVAL;
    }
    if (wd_usec && *wd_usec) {
        unsigned long long us = 0, pid = 0;
        if (parse_u64(wd_usec, &us) || us == 0 || us > UINT64_MAX / 1000) {
            LOG_E(M, "WATCHDOG_USEC '%s' is not a positive number of microseconds: no service watchdog", wd_usec);
        } else if (wd_pid && *wd_pid && (parse_u64(wd_pid, &pid) || pid > INT_MAX)) {
            LOG_E(M, "WATCHDOG_PID '%s' is not a process id: no service watchdog", wd_pid);
        } else if (wd_pid && *wd_pid && (pid_t)pid != self) {
            LOG_I(M, "WATCHDOG_PID %llu is not this process (%d): the service watchdog is not ours", pid, (int)self);
        } else {
            n->watchdog_ns = (uint64_t)us * 1000u;
        }
    }
    n->addr.sun_family = AF_UNIX;
    memcpy(n->addr.sun_path, sock, len);
    if (sock[0] == '@') n->addr.sun_path[0] = 0; /* abstract namespace: the length counts the name only */
    n->addr_len = (socklen_t)(offsetof(struct sockaddr_un, sun_path) + len + (sock[0] == '@' ? 0 : 1));
    n->fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (n->fd < 0) {
        int e = errno;
        LOG_E(M, "socket(AF_UNIX, SOCK_DGRAM): %s: no notifications", strerror(e));
        none(n);
        return -e;
    }
    LOG_D(M, "notifying %s%s", sock, n->watchdog_ns ? ", service watchdog on" : "");
    return 0;
}

int avb_sdn_open(struct avb_sdn *n)
{
    return avb_sdn_open_from(n, getenv("NOTIFY_SOCKET"), getenv("WATCHDOG_USEC"), getenv("WATCHDOG_PID"), getpid());
}

int avb_sdn_send(struct avb_sdn *n, const char *msg)
{
    if (n->fd < 0) return -ENOTCONN;
    ssize_t w = sendto(n->fd, msg, strlen(msg), MSG_DONTWAIT | MSG_NOSIGNAL, (const struct sockaddr *)&n->addr,
                       n->addr_len);
    if (w < 0) {
        int e = errno;
        if (n->failed++ == 0) LOG_W(M, "notification '%.40s' refused: %s (further failures counted only)", msg, strerror(e));
        return -e;
    }
    n->sent++;
    return 0;
}

int avb_sdn_sendf(struct avb_sdn *n, const char *fmt, ...)
{
    if (n->fd < 0) return -ENOTCONN;
    char buf[AVB_SDN_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (k < 0) return -EINVAL;
    return avb_sdn_send(n, buf); /* a longer message is cut at AVB_SDN_MSG_MAX - 1 bytes */
}

void avb_sdn_close(struct avb_sdn *n)
{
    if (n->fd >= 0) close(n->fd);
    none(n);
}
