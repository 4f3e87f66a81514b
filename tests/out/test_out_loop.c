/* SPDX-License-Identifier: Apache-2.0 */
/* test_out_loop.c — the outputs inside the running appliance: 300 frames of a capture stream through
 * the replay shim and the whole loop while the output thread drives a serial line (a pty the test
 * reads and decodes), the GPIO fake (every edge timestamped), VMC and iFacialMocap to UDP sockets
 * of this test. With every heap entry point of the process counted (tests/support/alloc_count.c)
 * the window of 300 frames shows zero allocations; the frame strobe has one rising edge per
 * processed frame, the face-present line follows the tracker frame by frame, every serial frame
 * decodes and every VMC datagram fits one Ethernet MTU. */
#include "../support/test.h"
#include "../support/alloc_count.h"
#include "../support/replay_fixture.h"
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <stdatomic.h>
#include <sys/socket.h>
#include <unistd.h>
#include "app/appliance.h"
#include "app/replay_exec.h"
#include "out/gpio.h"
#include "out/proto_dec.h"
#include "out/vmc.h"

#define FRAMES 300
#define CAPTURE "build/test-data/loop-310.pcap"
#define MAX_RES 4096

struct probe {
    uint32_t depth, results, arm_at, disarm_at, window;
    int armed, disarmed;
    int faces[MAX_RES];                 /* faces per result, in publish order */
    struct alloc_counts counts;
    long allocations;
};
static struct probe P;

/* readers of the outputs (test threads: they allocate nothing either) */
static int pty_master = -1, vmc_fd = -1, ifm_fd = -1;
static _Atomic int readers_stop;
static struct proto_dec dec;
static uint32_t vmc_dgrams, vmc_max, vmc_bad, ifm_dgrams, ifm_bad;
static char ifm_last[IFM_TEXT_MAX + 1];

static void *line_reader(void *arg)
{
    (void)arg;
    uint8_t buf[4096];
    while (!atomic_load(&readers_stop)) {
        struct pollfd p[3] = { { pty_master, POLLIN, 0 }, { vmc_fd, POLLIN, 0 }, { ifm_fd, POLLIN, 0 } };
        if (poll(p, 3, 20) <= 0) continue;
        if (p[0].revents & POLLIN) {
            ssize_t n = read(pty_master, buf, sizeof buf);
            for (ssize_t i = 0; i < n; i++) proto_dec_byte(&dec, buf[i]);
        }
        if (p[1].revents & POLLIN) {
            static uint8_t d[65536];
            ssize_t n = recv(vmc_fd, d, sizeof d, 0);
            if (n > 0) {
                vmc_dgrams++;
                if ((uint32_t)n > vmc_max) vmc_max = (uint32_t)n;
                if (memcmp(d, "#bundle", 8) || n % 4) vmc_bad++;
            }
        }
        if (p[2].revents & POLLIN) {
            ssize_t n = recv(ifm_fd, ifm_last, IFM_TEXT_MAX, 0);
            if (n > 0) {
                ifm_last[n] = 0;
                ifm_dgrams++;
                if (!strstr(ifm_last, "mouthSmile_L-") || !strstr(ifm_last, "|=head#") || !strstr(ifm_last, "jawLeft-")) ifm_bad++;
            }
        }
    }
    return NULL;
}

static int udp_sink(int *port)
{
    int fd = socket(AF_INET, SOCK_DGRAM, 0);
    struct sockaddr_in a = { .sin_family = AF_INET, .sin_addr.s_addr = htonl(INADDR_LOOPBACK) };
    socklen_t l = sizeof a;
    if (fd < 0 || bind(fd, (struct sockaddr *)&a, sizeof a) || getsockname(fd, (struct sockaddr *)&a, &l)) return -1;
    int big = 1 << 20;
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
    *port = ntohs(a.sin_port);
    return fd;
}

static void on_depth(void *ctx, const struct kin_frame *f, const struct pre_depth *d)
{
    (void)ctx; (void)d;
    P.depth++;
    /* the counted window in the device's frame numbers: a loaded machine skips frames, the window
     * still closes */
    uint32_t seq = f->info->frame_seq;
    if (!P.armed && seq >= P.arm_at) { alloc_count_arm(); P.armed = 1; }
    if (P.armed && !P.disarmed) {
        P.window++;
        if (seq >= P.disarm_at) {
            alloc_count_disarm();
            alloc_count_get(&P.counts);
            P.allocations = alloc_count_allocations();
            P.disarmed = 1;
        }
    }
}

static void on_result(void *ctx, const struct rn_result *res)
{
    (void)ctx;
    if (P.results < MAX_RES) P.faces[P.results] = res->faces.n;
    P.results++;
}

static struct avb_app app;

TEST(outputs_run_with_the_loop_and_allocate_nothing)
{
    static struct avb_settings s;
    CHECK_EQ_INT(avb_settings_load(&s, NULL), 0);
    pty_master = posix_openpt(O_RDWR | O_NOCTTY);
    if (pty_master < 0 || grantpt(pty_master) || unlockpt(pty_master)) SKIP("no pseudo-terminal (posix_openpt)");
    int vport = 0, iport = 0;
    vmc_fd = udp_sink(&vport);
    ifm_fd = udp_sink(&iport);
    CHECK(vmc_fd >= 0 && ifm_fd >= 0);
    snprintf(s.serial.port, sizeof s.serial.port, "%s", ptsname(pty_master));
    s.serial.arkit = true;
    snprintf(s.gpio.chip, sizeof s.gpio.chip, "fake");
    snprintf(s.udp.vmc, sizeof s.udp.vmc, "127.0.0.1:%d", vport);
    snprintf(s.udp.ifm, sizeof s.udp.ifm, "127.0.0.1:%d", iport);
    s.run.max_frames = FRAMES + 4;
    s.run.stats_interval_ms = 500;
    s.run.idle_timeout_ms = 3000;
    s.kinect.led = AVB_LED_KEEP;
    proto_dec_init(&dec);
    pthread_t th;
    CHECK_EQ_INT(pthread_create(&th, NULL, line_reader, NULL), 0);
    P.arm_at = 2;
    P.disarm_at = P.arm_at + FRAMES;
    struct avb_app_hooks hooks = { NULL, on_depth, NULL, on_result };
    int r = avb_app_open(&app, &s, NULL);
    CHECK_EQ_INT(r, 0);
    if (!r) r = avb_app_run(&app, &hooks, 1);
    CHECK_EQ_INT(r, 0);
    struct out_counts c;
    out_get_counts(app.out, &c);
    usleep(200000);
    atomic_store(&readers_stop, 1);
    pthread_join(th, NULL);

    NOTE("%u depth frames, %u results; while armed (%u frames): malloc %ld calloc %ld realloc %ld free %ld", P.depth,
         P.results, FRAMES, P.counts.malloc, P.counts.calloc, P.counts.realloc, P.counts.free);
    NOTE("%u depth frames processed in the counted window of %u", P.window, FRAMES);
    CHECK(P.disarmed);
    CHECK(P.window >= FRAMES / 2);
    CHECK_EQ_INT(P.allocations, 0);
    CHECK_EQ_INT(P.counts.free, 0);

    /* the output thread took every result, but for the few a loaded machine lets the processing
     * thread overtake (latest state wins: an overtaken result is counted, never queued) */
    NOTE("outputs: %u results taken (%u overtaken), %u faces + %u status frames sent, %u dropped busy, %u strobes, %u UDP datagrams (%u errors)",
         c.results, c.missed, c.faces_sent, c.status_sent, c.link_dropped, c.strobes, c.udp_sent, c.udp_errors);
    CHECK_EQ_INT(c.results + c.missed, P.results);
    CHECK(c.missed <= P.results / 50);

    /* GPIO: strobe rising edges one to one with frames; face present = faces > 0 at every strobe */
    uint32_t ne;
    const struct gpio_edge *e = gpio_fake_edges(&ne);
    int strobe = -1, face = -1, hb = -1;
    for (int l = 0; l < 3; l++) {
        const char *n = gpio_fake_line_name(l);
        if (n && !strcmp(n, "avb-strobe")) strobe = l;
        if (n && !strcmp(n, "avb-face")) face = l;
        if (n && !strcmp(n, "avb-heartbeat")) hb = l;
    }
    CHECK(strobe >= 0 && face >= 0 && hb >= 0);
    uint32_t rises = 0, falls = 0, mism = 0, hb_edges = 0, face_edges = 0, with_face = 0;
    int face_level = 0;
    uint64_t min_pulse = UINT64_MAX, t_rise = 0;
    for (uint32_t i = 0; i < ne; i++) {
        if (e[i].line == face) { face_level = e[i].value; face_edges++; }
        if (e[i].line == hb) hb_edges++;
        if (e[i].line != strobe) continue;
        if (e[i].value) {
            if (!c.missed && !c.strobes_merged && rises < MAX_RES && face_level != (P.faces[rises] > 0)) mism++; /* one to one */
            with_face += face_level;
            rises++;
            t_rise = e[i].t_ns;
        } else {
            falls++;
            if (e[i].t_ns - t_rise < min_pulse) min_pulse = e[i].t_ns - t_rise;
        }
    }
    NOTE("gpio fake: %u edges; strobe %u rising / %u falling (shortest pulse %.2f ms), face line %u edges, high at %u "
         "strobes, %u mismatches with the tracker; heartbeat %u edges", ne, rises, falls, min_pulse / 1e6, face_edges,
         with_face, mism, hb_edges);
    CHECK_EQ_INT(rises, c.strobes);
    CHECK_EQ_INT(rises + c.strobes_merged, c.results);   /* a late result extends the pulse */
    CHECK(c.strobes_merged <= c.results / 10);
    CHECK(falls + 1 >= rises && falls <= rises);
    CHECK(min_pulse >= 1000000);             /* gpio.strobe_us = 1000 */
    CHECK_EQ_INT(mism, 0);
    CHECK(with_face + 15 >= c.results);      /* the face, after the first sweep */
    CHECK(face_edges >= 1);                  /* the face appears after the first frames */
    CHECK(hb_edges >= 2 * (FRAMES / 30) - 2); /* about 1 Hz: two edges a second */

    /* serial: every frame decodes */
    NOTE("serial: %u frames decoded (%u faces, %u status), CRC errors %u, gaps %u; budget with ARKit: 1 face",
         dec.st.frames, dec.st.faces_frames, dec.st.status_frames, dec.st.crc_errors, dec.st.seq_gaps);
    CHECK_EQ_INT(dec.st.faces_frames, c.faces_sent);
    CHECK(c.faces_sent + c.link_dropped == c.results);
    CHECK_EQ_INT(dec.st.crc_errors + dec.st.cobs_errors + dec.st.seq_gaps, 0);

    /* UDP */
    NOTE("vmc: %u datagrams, largest %u bytes; ifm: %u datagrams", vmc_dgrams, vmc_max, ifm_dgrams);
    CHECK(vmc_dgrams >= 2 * P.results);      /* 63 Blend/Val do not fit one datagram */
    CHECK(vmc_max <= VMC_DGRAM_MAX);
    CHECK_EQ_INT(vmc_bad, 0);
    CHECK_EQ_INT(ifm_dgrams, c.results);
    CHECK_EQ_INT(ifm_bad, 0);
    NOTE("ifm sample: %.120s...", ifm_last);
    avb_app_close(&app);
}

int main(int argc, char **argv)
{
    (void)argc;
    if (test_replay_setup(CAPTURE, "0.5", argv)) return 1;   /* half pace, as tests/loop: the proof is about allocations */
    RUN(outputs_run_with_the_loop_and_allocate_nothing);
    return test_summary();
}
