/* SPDX-License-Identifier: Apache-2.0 */
/* udp.c — connected non-blocking UDP sender (udp.h). */
#include "out/udp.h"
#include <errno.h>
#include <netdb.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>
#include "core/log.h"

int udp_open(struct udp *u, const char *hostport, int default_port, const char *what)
{
    memset(u, 0, sizeof *u);
    u->fd = -1;
    u->what = what;
    char host[200], port[16];
    snprintf(port, sizeof port, "%d", default_port);
    const char *c = strrchr(hostport, ':');
    if (hostport[0] == '[') {                      /* [v6]:port */
        const char *e = strchr(hostport, ']');
        if (!e) { LOG_E("udp", "[udp] %s = %s: missing ']'", what, hostport); return -EINVAL; }
        snprintf(host, sizeof host, "%.*s", (int)(e - hostport - 1), hostport + 1);
        if (e[1] == ':') snprintf(port, sizeof port, "%s", e + 2);
    } else if (c && strchr(hostport, ':') == c) {  /* host:port */
        snprintf(host, sizeof host, "%.*s", (int)(c - hostport), hostport);
        snprintf(port, sizeof port, "%s", c + 1);
    } else {
        snprintf(host, sizeof host, "%s", hostport);
    }
    struct addrinfo hints = { .ai_family = AF_UNSPEC, .ai_socktype = SOCK_DGRAM, .ai_flags = AI_NUMERICSERV }, *res;
    int r = getaddrinfo(host, port, &hints, &res);
    if (r) { LOG_E("udp", "[udp] %s = %s: %s", what, hostport, gai_strerror(r)); return -EINVAL; }
    int err = -ENOENT;
    for (struct addrinfo *a = res; a; a = a->ai_next) {
        int fd = socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
        if (fd < 0) { err = -errno; continue; }
        if (connect(fd, a->ai_addr, a->ai_addrlen) == 0) { u->fd = fd; break; }
        err = -errno;
        close(fd);
    }
    freeaddrinfo(res);
    if (u->fd < 0) { LOG_E("udp", "[udp] %s = %s: %s", what, hostport, strerror(-err)); return err; }
    snprintf(u->peer, sizeof u->peer, "%.200s:%.15s", host, port);
    LOG_I("udp", "%s -> %s", what, u->peer);
    return 0;
}

int udp_send(struct udp *u, const void *buf, size_t n)
{
    if (u->fd < 0) return -EBADF;
    ssize_t w = send(u->fd, buf, n, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (w < 0) return errno == EWOULDBLOCK ? -EAGAIN : -errno;
    return w == (ssize_t)n ? 0 : -EMSGSIZE;
}

void udp_close(struct udp *u)
{
    if (u->fd >= 0) close(u->fd);
    u->fd = -1;
}
