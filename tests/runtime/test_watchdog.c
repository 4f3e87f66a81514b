/* SPDX-License-Identifier: Apache-2.0 */
/* test_watchdog.c — the sd_notify protocol (path and abstract sockets, WATCHDOG_USEC/PID rules, bad
 * values) and the health gate (READY=1 at the first healthy tick, WATCHDOG=1 every half interval
 * only while frames (and outputs, once required) are fresh, one STATUS on the way down, STOPPING=1,
 * the hardware watchdog petted by writes and closed with 'V'), on a simulated clock. */
#include "../support/test.h"
#include <errno.h>
#include <fcntl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>
#include "core/log.h"
#include "core/sdnotify.h"
#include "core/watchdog.h"

#define MS 1000000ull

/* A fake service manager: a datagram socket bound to a path or an abstract name. */
static int listen_on(const char *name)
{
    int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    struct sockaddr_un a = { .sun_family = AF_UNIX };
    size_t len = strlen(name);
    memcpy(a.sun_path, name, len);
    socklen_t al = (socklen_t)(offsetof(struct sockaddr_un, sun_path) + len + 1);
    if (name[0] == '@') { a.sun_path[0] = 0; al--; }
    else unlink(name);
    if (fd < 0 || bind(fd, (struct sockaddr *)&a, al) != 0) { if (fd >= 0) close(fd); return -1; }
    return fd;
}

/* The next datagram, or "" when none is waiting. */
static const char *next_msg(int fd)
{
    static char buf[1024];
    ssize_t n = recv(fd, buf, sizeof buf - 1, MSG_DONTWAIT);
    buf[n > 0 ? n : 0] = 0;
    return buf;
}

static int count_msgs(int fd, const char *what)
{
    int n = 0;
    for (const char *m; *(m = next_msg(fd));) n += strstr(m, what) != NULL;
    return n;
}

TEST(sdn_path_socket)
{
    char path[64];
    snprintf(path, sizeof path, "/tmp/avb_sdn_%d.sock", (int)getpid());
    int l = listen_on(path);
    CHECK(l >= 0);
    struct avb_sdn n;
    CHECK_EQ_INT(avb_sdn_open_from(&n, path, "3000000", NULL, getpid()), 0);
    CHECK_EQ_INT(n.watchdog_ns, 3000000000ull);
    CHECK_EQ_INT(avb_sdn_send(&n, "READY=1\nSTATUS=streaming"), 0);
    CHECK(!strcmp(next_msg(l), "READY=1\nSTATUS=streaming"));
    CHECK_EQ_INT(avb_sdn_sendf(&n, "STATUS=faces %d", 2), 0);
    CHECK(!strcmp(next_msg(l), "STATUS=faces 2"));
    CHECK_EQ_INT(n.sent, 2);
    close(l);
    unlink(path);
    /* the manager went away: refused, counted, never blocking */
    CHECK(avb_sdn_send(&n, "WATCHDOG=1") < 0);
    CHECK_EQ_INT(n.failed, 1);
    avb_sdn_close(&n);
    CHECK_EQ_INT(n.fd, -1);
}

TEST(sdn_abstract_socket)
{
    char name[64];
    snprintf(name, sizeof name, "@avb_sdn_test_%d", (int)getpid());
    int l = listen_on(name);
    CHECK(l >= 0);
    struct avb_sdn n;
    CHECK_EQ_INT(avb_sdn_open_from(&n, name, NULL, NULL, getpid()), 0);
    CHECK_EQ_INT(n.watchdog_ns, 0);
    CHECK_EQ_INT(avb_sdn_send(&n, "WATCHDOG=1"), 0);
    CHECK(!strcmp(next_msg(l), "WATCHDOG=1"));
    avb_sdn_close(&n);
    /* the name with a trailing NUL counted would be another abstract address: nothing arrives there */
    char other[70];
    snprintf(other, sizeof other, "%s_", name);
    CHECK_EQ_INT(avb_sdn_open_from(&n, other, NULL, NULL, getpid()), 0);
    CHECK(avb_sdn_send(&n, "READY=1") == -ECONNREFUSED);
    CHECK(!*next_msg(l));
    avb_sdn_close(&n);
    close(l);
}

TEST(sdn_environment_rules)
{
    struct avb_sdn n;
    CHECK_EQ_INT(avb_sdn_open_from(&n, NULL, "1000", NULL, 1), -ENOENT);
    CHECK_EQ_INT(avb_sdn_send(&n, "READY=1"), -ENOTCONN); /* a no-op object */
    CHECK_EQ_INT(avb_sdn_open_from(&n, "relative.sock", NULL, NULL, 1), -EINVAL);
    char longname[200];
    memset(longname, 'a', sizeof longname - 1);
    longname[0] = '/';
    longname[sizeof longname - 1] = 0;
    CHECK_EQ_INT(avb_sdn_open_from(&n, longname, NULL, NULL, 1), -EINVAL);
    /* WATCHDOG_PID names another process: not our watchdog; ours: on; junk: off */
    CHECK_EQ_INT(avb_sdn_open_from(&n, "@x", "2000000", "4242", 77), 0);
    CHECK_EQ_INT(n.watchdog_ns, 0);
    avb_sdn_close(&n);
    CHECK_EQ_INT(avb_sdn_open_from(&n, "@x", "2000000", "77", 77), 0);
    CHECK_EQ_INT(n.watchdog_ns, 2000000000ull);
    avb_sdn_close(&n);
    CHECK_EQ_INT(avb_sdn_open_from(&n, "@x", "2s", NULL, 77), 0);
    CHECK_EQ_INT(n.watchdog_ns, 0);
    avb_sdn_close(&n);
    CHECK_EQ_INT(avb_sdn_open_from(&n, "@x", "-5", NULL, 77), 0);
    CHECK_EQ_INT(n.watchdog_ns, 0);
    avb_sdn_close(&n);
}

/* A gate on a fake manager with WATCHDOG_USEC = 2 s and a 1 s window. */
static int gate(struct avb_wd *wd, const char *name, const struct avb_wd_settings *s)
{
    int l = listen_on(name);
    setenv("NOTIFY_SOCKET", name, 1);
    setenv("WATCHDOG_USEC", "2000000", 1);
    unsetenv("WATCHDOG_PID");
    int r = avb_wd_open(wd, s);
    unsetenv("NOTIFY_SOCKET");
    unsetenv("WATCHDOG_USEC");
    return r ? -1 : l;
}

TEST(gate_pings_only_while_frames_arrive)
{
    char name[64];
    snprintf(name, sizeof name, "@avb_wd_test_%d", (int)getpid());
    struct avb_wd_settings s = { .window_ms = 1000, .device = "", .device_timeout_s = 0 };
    static struct avb_wd wd;
    int l = gate(&wd, name, &s);
    CHECK(l >= 0);
    CHECK(strstr(next_msg(l), "STATUS=starting") != NULL);
    uint64_t t = 1000 * MS;
    /* no frame yet: not ready, no ping */
    for (int i = 0; i < 100; i++) CHECK_EQ_INT(avb_wd_tick(&wd, t += 10 * MS), 0);
    CHECK(!*next_msg(l));
    /* frames every 33 ms for 5 s: READY=1 once, then WATCHDOG=1 every 1 s (half of 2 s) */
    uint64_t t0 = t;
    int pings = 0, ready = 0;
    for (int i = 0; i < 150; i++) {
        t += 33 * MS;
        avb_wd_feed(&wd, AVB_WD_FRAMES, t);
        CHECK_EQ_INT(avb_wd_tick(&wd, t), 1);
        for (const char *m; *(m = next_msg(l));) {
            if (!strcmp(m, "READY=1\nSTATUS=streaming")) { ready++; CHECK_EQ_INT(pings, 0); }
            else if (!strcmp(m, "WATCHDOG=1")) pings++;
            else { NOTE("unexpected '%s'", m); CHECK(0); }
        }
    }
    NOTE("%.2f s of frames: READY=1 x%d, WATCHDOG=1 x%d", (t - t0) / 1e9, ready, pings);
    CHECK_EQ_INT(ready, 1);
    CHECK(pings >= 4 && pings <= 6);
    CHECK_EQ_INT(wd.pings, (uint32_t)pings);
    /* frames stop: healthy for the window, then one STATUS and no ping for the next 10 s */
    uint64_t t_last = t;
    int down = 0, late = 0;
    for (int i = 0; i < 1000; i++) {
        t += 10 * MS;
        int h = avb_wd_tick(&wd, t);
        CHECK(h == (t - t_last <= 1000 * MS));
        for (const char *m; *(m = next_msg(l));) {
            if (strstr(m, "STATUS=unhealthy: no frame for 1000 ms")) down++;
            else if (!strcmp(m, "WATCHDOG=1")) late += t - t_last > 1000 * MS;
        }
    }
    CHECK_EQ_INT(down, 1);
    CHECK_EQ_INT(late, 0);
    /* frames come back: pings resume without a second READY=1 */
    avb_wd_feed(&wd, AVB_WD_FRAMES, t += 33 * MS);
    CHECK_EQ_INT(avb_wd_tick(&wd, t), 1);
    CHECK(strstr(next_msg(l), "STATUS=streaming again") != NULL);
    CHECK(!strcmp(next_msg(l), "WATCHDOG=1"));
    avb_wd_stop(&wd, "stopped by a signal");
    CHECK(!strcmp(next_msg(l), "STOPPING=1\nSTATUS=stopped by a signal"));
    close(l);
}

/* Sensor lost: the frames source made stale at once (fed 0) stops the pings on the next tick, the
 * grace extends WATCHDOG_USEC, grace 0 restores the environment's value; without a service
 * watchdog the grace sends nothing. */
TEST(gate_sensor_lost_grace)
{
    char name[64];
    snprintf(name, sizeof name, "@avb_wd_grace_%d", (int)getpid());
    struct avb_wd_settings s = { .window_ms = 1000, .device = "", .device_timeout_s = 0 };
    static struct avb_wd wd;
    int l = gate(&wd, name, &s);
    CHECK(l >= 0);
    uint64_t t = 1000 * MS;
    for (int i = 0; i < 10; i++) { avb_wd_feed(&wd, AVB_WD_FRAMES, t += 33 * MS); avb_wd_tick(&wd, t); }
    CHECK(count_msgs(l, "READY=1") == 1);
    avb_wd_feed(&wd, AVB_WD_FRAMES, 0);        /* the Kinect left */
    avb_wd_grace(&wd, 70);
    CHECK(!strcmp(next_msg(l), "WATCHDOG_USEC=70000000"));
    CHECK_EQ_INT(avb_wd_tick(&wd, t += 1 * MS), 0);
    CHECK(strstr(next_msg(l), "STATUS=unhealthy") != NULL);
    int pings = 0;
    for (int i = 0; i < 300; i++) { avb_wd_tick(&wd, t += 10 * MS); pings += count_msgs(l, "WATCHDOG=1"); }
    CHECK_EQ_INT(pings, 0);
    avb_wd_grace(&wd, 0);                       /* back */
    CHECK(!strcmp(next_msg(l), "WATCHDOG_USEC=2000000"));
    avb_wd_feed(&wd, AVB_WD_FRAMES, t += 33 * MS);
    CHECK_EQ_INT(avb_wd_tick(&wd, t), 1);
    CHECK(count_msgs(l, "WATCHDOG=1") == 1);
    close(l);
    static struct avb_wd none;
    unsetenv("NOTIFY_SOCKET");
    CHECK_EQ_INT(avb_wd_open(&none, &s), 0);
    avb_wd_grace(&none, 70);                    /* no manager, no watchdog: a no-op */
    CHECK_EQ_INT(none.sdn.sent, 0);
}

TEST(gate_requires_outputs_once_asked)
{
    char name[64];
    snprintf(name, sizeof name, "@avb_wd_out_%d", (int)getpid());
    struct avb_wd_settings s = { .window_ms = 500, .device = "", .device_timeout_s = 0 };
    static struct avb_wd wd;
    int l = gate(&wd, name, &s);
    CHECK(l >= 0);
    next_msg(l);
    avb_wd_require(&wd, AVB_WD_OUTPUTS);
    uint64_t t = 1000 * MS;
    /* frames alone are not enough any more */
    for (int i = 0; i < 60; i++) { avb_wd_feed(&wd, AVB_WD_FRAMES, t += 33 * MS); CHECK_EQ_INT(avb_wd_tick(&wd, t), 0); }
    CHECK_EQ_INT(count_msgs(l, "READY=1"), 0);
    /* outputs flow (as from another thread: the feed is one atomic store) */
    for (int i = 0; i < 60; i++) {
        t += 33 * MS;
        avb_wd_feed(&wd, AVB_WD_FRAMES, t);
        avb_wd_feed(&wd, AVB_WD_OUTPUTS, t);
        CHECK_EQ_INT(avb_wd_tick(&wd, t), 1);
    }
    /* a hung display: outputs stale while frames still arrive -> unhealthy, named */
    int down = 0;
    for (int i = 0; i < 60; i++) {
        avb_wd_feed(&wd, AVB_WD_FRAMES, t += 33 * MS);
        avb_wd_tick(&wd, t);
        for (const char *m; *(m = next_msg(l));) down += strstr(m, "no output frame for 500 ms") != NULL;
    }
    CHECK_EQ_INT(down, 1);
    CHECK_EQ_INT(avb_wd_tick(&wd, t), 0);
    avb_wd_stop(&wd, "done");
    close(l);
}

TEST(hardware_watchdog_petted_by_writes_and_magic_closed)
{
    char path[64];
    snprintf(path, sizeof path, "/tmp/avb_wdt_%d", (int)getpid());
    int fd = open(path, O_CREAT | O_TRUNC | O_WRONLY, 0600); /* a stand-in: a file records every write */
    CHECK(fd >= 0);
    close(fd);
    struct avb_wd_settings s = { .window_ms = 1000, .device_timeout_s = 4 };
    snprintf(s.device, sizeof s.device, "%s", path);
    unsetenv("NOTIFY_SOCKET");
    static struct avb_wd wd;
    CHECK_EQ_INT(avb_wd_open(&wd, &s), 0);
    CHECK_EQ_INT(wd.dev_period_ns, 2000 * MS); /* half of the 4 s timeout */
    uint64_t t = 1000 * MS;
    for (int i = 0; i < 300; i++) { avb_wd_feed(&wd, AVB_WD_FRAMES, t += 33 * MS); avb_wd_tick(&wd, t); } /* 9.9 s */
    for (int i = 0; i < 300; i++) avb_wd_tick(&wd, t += 33 * MS);                                       /* stale */
    avb_wd_stop(&wd, "done");
    char buf[64] = "";
    fd = open(path, O_RDONLY);
    ssize_t n = read(fd, buf, sizeof buf - 1);
    close(fd);
    unlink(path);
    buf[n > 0 ? n : 0] = 0;
    NOTE("hardware watchdog writes: '%s'", buf);
    /* frames from 1.03 to 10.9 s, healthy until 11.9 s: pets at 1.03, 3.03 ... 11.03 s; none while
     * stale; then the magic close */
    CHECK(!strcmp(buf, "......V"));
    CHECK_EQ_INT(wd.pets, 6);
    /* a device that cannot be opened is an error naming it */
    snprintf(s.device, sizeof s.device, "/nonexistent/watchdog");
    CHECK_EQ_INT(avb_wd_open(&wd, &s), -ENOENT);
    avb_wd_stop(&wd, "done");
}

int main(void)
{
    avb_log_set_level(AVB_LOG_ERROR);
    RUN(sdn_path_socket);
    RUN(sdn_abstract_socket);
    RUN(sdn_environment_rules);
    RUN(gate_pings_only_while_frames_arrive);
    RUN(gate_sensor_lost_grace);
    RUN(gate_requires_outputs_once_asked);
    RUN(hardware_watchdog_petted_by_writes_and_magic_closed);
    return test_summary();
}
