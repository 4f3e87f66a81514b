/* SPDX-License-Identifier: Apache-2.0 */
/* serial.c — raw 8N1 termios line, non-blocking (serial.h). */
#include "out/serial.h"
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>
#include "core/log.h"

#define M "serial"

static const struct { int baud; speed_t sp; } speeds[] = {
    { 1200, B1200 }, { 2400, B2400 }, { 4800, B4800 }, { 9600, B9600 }, { 19200, B19200 },
    { 38400, B38400 }, { 57600, B57600 }, { 115200, B115200 }, { 230400, B230400 },
    { 460800, B460800 }, { 500000, B500000 }, { 576000, B576000 }, { 921600, B921600 },
    { 1000000, B1000000 }, { 1152000, B1152000 }, { 1500000, B1500000 }, { 2000000, B2000000 },
    { 2500000, B2500000 }, { 3000000, B3000000 }, { 3500000, B3500000 }, { 4000000, B4000000 },
};

unsigned ser_speed(int baud)
{
    for (size_t i = 0; i < sizeof speeds / sizeof speeds[0]; i++)
        if (speeds[i].baud == baud) return (unsigned)speeds[i].sp;
    return 0;
}

void ser_init(struct ser *s, const char *path, int baud, int rtscts)
{
    memset(s, 0, sizeof *s);
    snprintf(s->path, sizeof s->path, "%s", path);
    s->baud = baud;
    s->rtscts = rtscts;
    s->fd = -1;
}

int ser_present(const struct ser *s)
{
    struct stat st;
    return stat(s->path, &st) == 0;
}

static int fail(struct ser *s, int err, const char *what)
{
    if (s->last_err != err) LOG_W(M, "%s: %s: %s", s->path, what, strerror(err));
    s->last_err = err;
    if (s->fd >= 0) close(s->fd);
    s->fd = -1;
    return -err;
}

int ser_open(struct ser *s)
{
    speed_t sp = (speed_t)ser_speed(s->baud);
    if (!sp) { LOG_E(M, "[serial] baud = %d is not a termios rate (e.g. 115200, 921600)", s->baud); return -EINVAL; }
    if (s->fd >= 0) return 0;
    s->fd = open(s->path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (s->fd < 0) return fail(s, errno, "open");
    struct termios t, back;
    if (tcgetattr(s->fd, &t)) return fail(s, errno, "not a terminal (tcgetattr)");
    cfmakeraw(&t);
    t.c_cflag &= ~(tcflag_t)(CSIZE | PARENB | CSTOPB | CRTSCTS);
    t.c_cflag |= CS8 | CLOCAL | CREAD | (s->rtscts ? CRTSCTS : 0);
    t.c_iflag &= ~(tcflag_t)(IXON | IXOFF | IXANY);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    if (cfsetispeed(&t, sp) || cfsetospeed(&t, sp)) return fail(s, errno, "cfsetspeed");
    if (tcsetattr(s->fd, TCSANOW, &t)) return fail(s, errno, "tcsetattr");
    if (tcgetattr(s->fd, &back)) return fail(s, errno, "tcgetattr (read back)");
    const char *bad = NULL;
    if (cfgetospeed(&back) != sp || cfgetispeed(&back) != sp) bad = "baud rate";
    else if ((back.c_cflag & CSIZE) != CS8) bad = "CS8 (8 data bits)";
    else if (back.c_cflag & PARENB) bad = "PARENB (no parity)";
    else if (back.c_cflag & CSTOPB) bad = "CSTOPB (one stop bit)";
    else if (!(back.c_cflag & CREAD)) bad = "CREAD";
    else if (!!(back.c_cflag & CRTSCTS) != !!s->rtscts) bad = "CRTSCTS (flow control)";
    else if (back.c_iflag & (IXON | IXOFF)) bad = "IXON/IXOFF (software flow control)";
    else if (back.c_lflag & (ICANON | ECHO | ISIG)) bad = "ICANON/ECHO/ISIG (raw mode)";
    else if (back.c_oflag & OPOST) bad = "OPOST (raw output)";
    if (bad) {
        LOG_E(M, "%s: the driver did not keep %s after tcsetattr ([serial] baud = %d)", s->path, bad, s->baud);
        close(s->fd);
        s->fd = -1;
        return -EIO;
    }
    tcflush(s->fd, TCIOFLUSH);
    if (s->last_err) LOG_I(M, "%s: open again at %d baud", s->path, s->baud);
    else LOG_I(M, "%s: open, %d baud 8N1 raw, non-blocking", s->path, s->baud);
    s->last_err = 0;
    return 0;
}

ssize_t ser_write(struct ser *s, const void *buf, size_t len)
{
    if (s->fd < 0) return -EBADF;
    ssize_t n = write(s->fd, buf, len);
    if (n >= 0) return n;
    if (errno == EAGAIN || errno == EINTR) return 0;
    return -errno;
}

int ser_wait_writable(struct ser *s, int timeout_ms)
{
    if (s->fd < 0) return -EBADF;
    struct pollfd p = { .fd = s->fd, .events = POLLOUT };
    int r = poll(&p, 1, timeout_ms);
    if (r < 0) return errno == EINTR ? 0 : -errno;
    if (r == 0) return 0;
    if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) return -EIO;
    return 1;
}

void ser_close(struct ser *s)
{
    if (s->fd >= 0) close(s->fd);
    s->fd = -1;
}
