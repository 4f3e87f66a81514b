/* SPDX-License-Identifier: Apache-2.0 */
/* SIGTERM/SIGINT stop a loop cleanly: a child polls avb_sig_fd(), sees the flag and exits 0. */
#include "../support/test.h"
#include "core/sig.h"
#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <sys/wait.h>
#include <unistd.h>

/* Child: install, report ready, run a poll loop with a 10 s watchdog (SIGALRM kills it = failure).
 * Exit codes: 0 clean stop seen through the fd and the flag with the right signal; 3..6 wrong. */
static void child_loop(int ready_fd, int expect_sig, int hang_after_stop)
{
    alarm(10);
    if (avb_sig_fd() != -1) _exit(3);
    if (avb_sig_install() || avb_sig_fd() < 0 || avb_sig_stop_requested()) _exit(4);
    char c = 'r';
    if (write(ready_fd, &c, 1) != 1) _exit(5);
    unsigned long iterations = 0;
    for (;;) {
        struct pollfd p = { avb_sig_fd(), POLLIN, 0 };
        int n = poll(&p, 1, 50); /* the loop's other work would be here */
        iterations++;
        if (n < 0 && errno != EINTR) _exit(6);
        if (n > 0 && (p.revents & POLLIN)) break;
    }
    if (!avb_sig_stop_requested() || avb_sig_last() != expect_sig) _exit(7);
    if (hang_after_stop) {
        c = 's';
        if (write(ready_fd, &c, 1) != 1) _exit(5);
        for (;;) pause(); /* a shutdown that never ends: only the second signal gets us out */
    }
    (void)iterations;
    _exit(0);
}

/* Returns the wait status of a child sent `sig` once (or twice with `hang`). */
static int run_child(int sig, int hang)
{
    int fds[2];
    if (pipe(fds)) return -1;
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) {
        close(fds[0]);
        child_loop(fds[1], sig, hang);
    }
    close(fds[1]);
    char c = 0;
    int st = -1;
    if (read(fds[0], &c, 1) == 1 && c == 'r') {
        usleep(20000); /* let it block in poll (not required: the fd stays readable either way) */
        kill(pid, sig);
        if (hang && read(fds[0], &c, 1) == 1 && c == 's') kill(pid, sig);
    }
    waitpid(pid, &st, 0);
    close(fds[0]);
    return st;
}

TEST(sigterm_stops_the_loop_with_status_0)
{
    int st = run_child(SIGTERM, 0);
    CHECK(WIFEXITED(st));
    CHECK_EQ_INT(WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st), 0);
}

TEST(sigint_stops_the_loop_with_status_0)
{
    int st = run_child(SIGINT, 0);
    CHECK(WIFEXITED(st));
    CHECK_EQ_INT(WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st), 0);
}

TEST(second_signal_kills_a_hung_shutdown)
{
    int st = run_child(SIGTERM, 1);
    CHECK(WIFSIGNALED(st));
    CHECK_EQ_INT(WIFSIGNALED(st) ? WTERMSIG(st) : -1, SIGTERM);
}

TEST(programmatic_stop_wakes_pollers)
{
    CHECK_EQ_INT(avb_sig_install(), 0);
    CHECK_EQ_INT(avb_sig_install(), 0); /* idempotent */
    struct pollfd p = { avb_sig_fd(), POLLIN, 0 };
    CHECK_EQ_INT(poll(&p, 1, 0), 0);
    CHECK(!avb_sig_stop_requested());
    avb_sig_request_stop();
    CHECK(avb_sig_stop_requested());
    CHECK_EQ_INT(avb_sig_last(), 0);
    CHECK_EQ_INT(poll(&p, 1, 0), 1);
    CHECK_EQ_INT(poll(&p, 1, 0), 1); /* stays readable for every poller */
}

int main(void)
{
    RUN(sigterm_stops_the_loop_with_status_0);
    RUN(sigint_stops_the_loop_with_status_0);
    RUN(second_signal_kills_a_hung_shutdown);
    RUN(programmatic_stop_wakes_pollers);
    return test_summary();
}
