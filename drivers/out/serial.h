/* SPDX-License-Identifier: Apache-2.0 */
/* serial.h — a UART or USB-CDC line to the display controller: raw 8N1 over termios, non-blocking.
 *
 *   struct ser s; ser_init(&s, "/dev/ttyUSB0", 921600, 0);
 *   ser_open(&s);                           0, or -errno (logged once per kind of failure)
 *   n = ser_write(&s, buf, len);            bytes taken (0 when the line is full), or -errno
 *   ser_close(&s);
 *
 * ser_open: open(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC), cfmakeraw, CS8, no parity, one stop
 * bit, CLOCAL | CREAD, no RTS/CTS unless rtscts, no XON/XOFF, VMIN = VTIME = 0, the baud rate on both
 * directions, tcsetattr(TCSANOW), then tcgetattr again and every one of those bits and both speeds
 * compared: a driver that rounds the rate or ignores a flag is refused (-EIO, naming the field).
 * ser_write never blocks: it writes what the kernel buffer takes now. A gone device (USB-CDC
 * unplugged, pty master closed) shows as -EIO/-ENXIO/-ENODEV/-EPIPE: close and reopen later.
 * Baud rates: the termios table from 1200 to 4000000 (ser_speed); others are refused.
 * Threads: one thread per line. Memory: none. */
#ifndef AVB_SERIAL_H
#define AVB_SERIAL_H
#include <stddef.h>
#include <sys/types.h>

#define SER_PATH_MAX 256

struct ser {
    char path[SER_PATH_MAX];
    int baud, rtscts;
    int fd;               /* -1 while closed */
    int last_err;         /* errno of the last failed open (logged once per value) */
};

/* The termios speed_t constant of a baud rate, or 0 when there is none. */
unsigned ser_speed(int baud);
void ser_init(struct ser *s, const char *path, int baud, int rtscts);
int ser_open(struct ser *s);
/* 1 when the device node exists (for the reopen poll). */
int ser_present(const struct ser *s);
ssize_t ser_write(struct ser *s, const void *buf, size_t len);
/* Waits up to timeout_ms for room to write (poll POLLOUT). 1 room, 0 timeout, -errno (HUP: -EIO). */
int ser_wait_writable(struct ser *s, int timeout_ms);
void ser_close(struct ser *s);
#endif
