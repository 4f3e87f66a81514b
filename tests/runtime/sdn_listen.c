/* SPDX-License-Identifier: Apache-2.0 */
/* sdn_listen.c — a fake service manager for the tests: binds an AF_UNIX datagram socket (a path, or
 * @name in the abstract namespace) and appends one line per datagram to OUT:
 *   <ms since start, monotonic><TAB><payload, newlines shown as '|'>
 * flushed at once. It writes "0<TAB>LISTENING" first, so a test knows the socket exists; it ends on
 * SIGTERM/SIGINT. Usage: sdn_listen SOCKET OUT */
#include <errno.h>
#include <signal.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

static volatile sig_atomic_t stop;
static void on_sig(int s) { (void)s; stop = 1; }

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

int main(int argc, char **argv)
{
    if (argc != 3) { fprintf(stderr, "usage: sdn_listen SOCKET OUT\n"); return 2; }
    const char *name = argv[1];
    struct sockaddr_un a = { .sun_family = AF_UNIX };
    size_t len = strlen(name);
    if (len >= sizeof a.sun_path) { fprintf(stderr, "sdn_listen: %s: name too long\n", name); return 2; }
    memcpy(a.sun_path, name, len);
    socklen_t al = (socklen_t)(offsetof(struct sockaddr_un, sun_path) + len + 1);
    if (name[0] == '@') { a.sun_path[0] = 0; al--; } else unlink(name);
    int fd = socket(AF_UNIX, SOCK_DGRAM, 0);
    if (fd < 0 || bind(fd, (struct sockaddr *)&a, al) != 0) { fprintf(stderr, "sdn_listen: %s: %s\n", name, strerror(errno)); return 1; }
    FILE *out = fopen(argv[2], "w");
    if (!out) { fprintf(stderr, "sdn_listen: %s: %s\n", argv[2], strerror(errno)); return 1; }
    struct sigaction sa = { .sa_handler = on_sig };
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGINT, &sa, NULL);
    double t0 = now_ms();
    fprintf(out, "0\tLISTENING\n");
    fflush(out);
    char buf[4096];
    while (!stop) {
        ssize_t n = recv(fd, buf, sizeof buf - 1, 0);
        if (n < 0) { if (errno == EINTR) continue; break; }
        for (ssize_t i = 0; i < n; i++) if (buf[i] == '\n') buf[i] = '|';
        buf[n] = 0;
        fprintf(out, "%.1f\t%s\n", now_ms() - t0, buf);
        fflush(out);
    }
    fclose(out);
    if (name[0] != '@') unlink(name);
    return 0;
}
