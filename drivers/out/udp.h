/* SPDX-License-Identifier: Apache-2.0 */
/* udp.h — a connected, non-blocking UDP sender (VMC, iFacialMocap). Nothing listens: the socket is
 * connect()ed to the receiver, so the kernel delivers to it only the receiver's own replies, and
 * nobody reads them.
 *
 *   struct udp u; udp_open(&u, "192.168.1.20:39539", 39539, "vmc");   (init: name lookup, allocates)
 *   udp_send(&u, buf, n);                                              (no allocation, never blocks)
 *   udp_close(&u);
 * HOST may be a name, an IPv4 address or [IPv6]; PORT defaults to default_port.
 * udp_send returns 0, or -errno: -EAGAIN (socket buffer full, the datagram is dropped),
 * -ECONNREFUSED (the receiver's port was closed: an ICMP reply to an earlier datagram), others. */
#ifndef AVB_UDP_H
#define AVB_UDP_H
#include <stddef.h>

struct udp {
    int fd;
    const char *what;
    char peer[224];
};

int udp_open(struct udp *u, const char *hostport, int default_port, const char *what);
int udp_send(struct udp *u, const void *buf, size_t n);
void udp_close(struct udp *u);
#endif
