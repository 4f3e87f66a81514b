/* SPDX-License-Identifier: Apache-2.0 */
/* test_replay_iso.c — the replay shim (linked in) on rp_gen trap captures, iso side: packet layout
 * for any transfer geometry, resubmission from callbacks, cancellation, pacing vs SPEED=0, a poll()
 * client, loop, stall, device leaving (also with libfreenect's nested stop loop), no allocation in
 * the steady state. */
#include <errno.h>
#include <libusb.h>
#include <poll.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "core/clock.h"
#include "core/log.h"
#include "rp_client.h"
#include "../support/alloc_count.h"
#include "../support/test.h"

static void stream_geometry(int n_xfers, int n_pkts, int slot)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.depth_urbs = 12;
    if (!mkcap(&o, "geom")) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, "0", 0), 0);
    libusb_device_handle *h = open_dev(0x02ae);
    CHECK(h != NULL);
    if (!h) { libusb_exit(ctx); return; }
    struct client c;
    CHECK_EQ_INT(client_start(&c, h, 0x82, n_xfers, n_pkts, slot), 0);
    pump(3, 5);
    CHECK_EQ_INT(c.callbacks, 0); /* nothing before the start register */
    CHECK_EQ_INT(write_reg(h, 0x06, 2, 1), 10);
    int total = o.depth_urbs * RPG_PKTS;
    for (int i = 0; i < 400 && (int)c.next_g < total / n_pkts * n_pkts; i++) pump(1, 10);
    CHECK_EQ_INT(c.bad, 0);
    CHECK_EQ_INT(c.next_g, total / n_pkts * n_pkts); /* every recorded packet, in order */
    CHECK_EQ_INT(c.by_status[LIBUSB_TRANSFER_COMPLETED], c.callbacks);
    int before = c.callbacks;
    pump(3, 5);
    CHECK_EQ_INT(c.callbacks, before); /* end of capture without loop: no more packets */
    CHECK(client_stop(&c) <= 2);
    CHECK_EQ_INT(c.by_status[LIBUSB_TRANSFER_CANCELLED], n_xfers);
    libusb_close(h);
    libusb_exit(ctx);
    CHECK_EQ_INT(stat_value("end_of_capture"), 1);
    CHECK_EQ_INT(stat_value("ep82_ended"), 1);
    CHECK_EQ_INT(stat_value("ep82_packets"), total);
    int frames = 0;
    for (int g = 0; g < total; g++) frames += g % 8 == 7 && rpg_pkt_len((uint32_t)g) >= 12;
    CHECK_EQ_INT(stat_value("ep82_frames"), frames);
}

TEST(iso_layout_16x16x1920) { stream_geometry(16, 16, 1920); }
TEST(iso_layout_5x7x2000) { stream_geometry(5, 7, 2000); }
TEST(iso_layout_3x32x1000_overflow) { stream_geometry(3, 32, 1000); }

TEST(cancellation)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    if (!mkcap(&o, "cancel")) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, NULL, 0), 0);
    libusb_device_handle *h = open_dev(0x02ae);
    if (!h) { CHECK(0); libusb_exit(ctx); return; }
    struct client c;
    CHECK_EQ_INT(client_start(&c, h, 0x81, 4, 16, 1920), 0); /* the video stream is never started */
    c.resubmit = 0;
    CHECK_EQ_INT(libusb_cancel_transfer(c.x[0]), 0);
    CHECK_EQ_INT(libusb_cancel_transfer(c.x[0]), LIBUSB_ERROR_NOT_FOUND);
    for (int i = 1; i < 4; i++) CHECK_EQ_INT(libusb_cancel_transfer(c.x[i]), 0);
    CHECK_EQ_INT(c.callbacks, 0); /* callbacks only inside handle_events */
    libusb_handle_events(ctx);   /* returns at once with all four (no 60 s wait) */
    CHECK_EQ_INT(c.by_status[LIBUSB_TRANSFER_CANCELLED], 4);
    CHECK_EQ_INT(libusb_cancel_transfer(c.x[1]), LIBUSB_ERROR_NOT_FOUND);
    /* resubmitted after cancellation, it works again */
    CHECK_EQ_INT(libusb_submit_transfer(c.x[1]), 0);
    CHECK_EQ_INT(libusb_submit_transfer(c.x[1]), LIBUSB_ERROR_BUSY);
    c.alive = 1;
    CHECK(client_stop(&c) == 1);
    CHECK_EQ_INT(c.by_status[LIBUSB_TRANSFER_CANCELLED], 5);
    libusb_close(h);
    libusb_exit(ctx);
}

/* Recorded pace: URBs 2 ms apart, then a 1000 s gap before URB 3. Nothing here measures how fast
 * the shim is; only that it does not deliver before the recorded time (lower bounds). */
TEST(pacing_recorded_vs_speed0)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.depth_urbs = 6;
    o.gap_us = 2000;
    o.big_gap_after = 3;
    o.big_gap_us = 1000000000ll;
    if (!mkcap(&o, "pace")) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, "0.1", 0), 0); /* 2 ms recorded = 20 ms here */
    libusb_device_handle *h = open_dev(0x02ae);
    if (!h) { CHECK(0); libusb_exit(ctx); return; }
    struct client c;
    CHECK_EQ_INT(client_start(&c, h, 0x82, 16, 16, 1920), 0);
    uint64_t t0 = avb_now_ns();
    CHECK_EQ_INT(write_reg(h, 0x06, 2, 1), 10);
    for (int i = 0; i < 200 && c.callbacks < 3; i++) pump(1, 20);
    CHECK_EQ_INT(c.callbacks, 3);
    if (c.callbacks >= 3) {
        double d1 = (double)(c.t_cb[1] - t0) / 1e6, d2 = (double)(c.t_cb[2] - t0) / 1e6;
        NOTE("paced at 0.1x: URB 1 after %.1f ms (recorded 20), URB 2 after %.1f ms (recorded 40)", d1, d2);
        CHECK(d1 >= 19.0 && d2 >= 39.0);
    }
    pump(5, 10);
    CHECK_EQ_INT(c.callbacks, 3); /* URB 3 is 10000 s away at this speed */
    struct timeval tv;
    CHECK_EQ_INT(libusb_get_next_timeout(ctx, &tv), 1);
    CHECK(tv.tv_sec > 9000 && tv.tv_sec <= 10000);
    client_stop(&c);
    libusb_close(h);
    libusb_exit(ctx);

    CHECK_EQ_INT(start(cap, "0", 0), 0); /* as fast as taken: the gap vanishes */
    h = open_dev(0x02ae);
    if (!h) { CHECK(0); libusb_exit(ctx); return; }
    CHECK_EQ_INT(client_start(&c, h, 0x82, 16, 16, 1920), 0);
    CHECK_EQ_INT(write_reg(h, 0x06, 2, 1), 10);
    for (int i = 0; i < 20 && c.callbacks < 6; i++) pump(1, 10);
    CHECK_EQ_INT(c.callbacks, 6);
    CHECK_EQ_INT(c.bad, 0);
    client_stop(&c);
    libusb_close(h);
    libusb_exit(ctx);
}

/* A poll()-driven client: libusb_get_pollfds + libusb_get_next_timeout, then a non-blocking
 * handle_events, at the recorded pace (x0.1: 20 ms between URBs). */
TEST(pollfd_client)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.depth_urbs = 5;
    if (!mkcap(&o, "pollfd")) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, "0.1", 0), 0);
    const struct libusb_pollfd **fds = libusb_get_pollfds(ctx);
    CHECK(fds && fds[0] && !fds[1] && fds[0]->events == POLLIN);
    CHECK_EQ_INT(libusb_pollfds_handle_timeouts(ctx), 0);
    libusb_device_handle *h = open_dev(0x02ae);
    if (!h || !fds || !fds[0]) { CHECK(0); libusb_exit(ctx); return; }
    struct client c;
    CHECK_EQ_INT(client_start(&c, h, 0x82, 16, 16, 1920), 0);
    CHECK_EQ_INT(write_reg(h, 0x06, 2, 1), 10);
    int polls = 0, woke = 0;
    for (int i = 0; i < 200 && c.callbacks < 5; i++) {
        struct timeval tv, zero = { 0, 0 };
        int ms = libusb_get_next_timeout(ctx, &tv) == 1 ? (int)(tv.tv_sec * 1000 + (tv.tv_usec + 999) / 1000) : 100;
        struct pollfd p = { fds[0]->fd, fds[0]->events, 0 };
        polls++;
        if (poll(&p, 1, ms) == 1) woke++;
        libusb_handle_events_timeout(ctx, &zero);
    }
    libusb_free_pollfds(fds);
    CHECK_EQ_INT(c.callbacks, 5);
    CHECK_EQ_INT(c.bad, 0);
    CHECK(woke >= 1);
    NOTE("5 URBs through poll(): %d polls, %d woken by the fd", polls, woke);
    struct pollfd p = { libusb_get_pollfds(ctx)[0]->fd, POLLIN, 0 };
    CHECK_EQ_INT(poll(&p, 1, 0), 0); /* nothing pending: not readable */
    client_stop(&c);
    libusb_close(h);
    libusb_exit(ctx);
}

TEST(loop_at_end)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.depth_urbs = 3;
    if (!mkcap(&o, "loop")) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, "0", 1), 0);
    libusb_device_handle *h = open_dev(0x02ae);
    if (!h) { CHECK(0); libusb_exit(ctx); return; }
    struct client c;
    CHECK_EQ_INT(client_start(&c, h, 0x82, 4, 16, 1920), 0);
    c.wrap = 3 * RPG_PKTS; /* after 3 URBs the pattern restarts at g = 0 */
    CHECK_EQ_INT(write_reg(h, 0x06, 2, 1), 10);
    for (int i = 0; i < 40 && c.callbacks < 10; i++) pump(1, 5);
    CHECK(c.callbacks >= 10);
    CHECK_EQ_INT(c.bad, 0);
    CHECK_EQ_INT(c.by_status[LIBUSB_TRANSFER_COMPLETED], c.callbacks);
    client_stop(&c);
    libusb_close(h);
    libusb_exit(ctx);
    CHECK(stat_value("ep82_loops") >= 3);
    CHECK_EQ_INT(stat_value("end_of_capture"), 0);
}

TEST(stall)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.depth_urbs = 4;
    o.stall_urb = 1;
    if (!mkcap(&o, "stall")) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, "0", 0), 0);
    libusb_device_handle *h = open_dev(0x02ae), *m = open_dev(0x02b0);
    if (!h || !m) { CHECK(0); libusb_exit(ctx); return; }
    struct client c;
    CHECK_EQ_INT(client_start(&c, h, 0x82, 16, 16, 1920), 0);
    CHECK_EQ_INT(write_reg(h, 0x06, 2, 1), 10);
    for (int i = 0; i < 20 && c.callbacks < 4; i++) pump(1, 5);
    CHECK_EQ_INT(c.callbacks, 4);
    CHECK_EQ_INT(c.by_status[LIBUSB_TRANSFER_STALL], 1);
    CHECK_EQ_INT(c.by_status[LIBUSB_TRANSFER_COMPLETED], 3);
    CHECK_EQ_INT(c.bad, 0);
    client_stop(&c);
    /* a recorded stalled control request: sync -> LIBUSB_ERROR_PIPE, async -> LIBUSB_TRANSFER_STALL */
    uint8_t b[16];
    CHECK_EQ_INT(libusb_control_transfer(m, 0xC0, 0x10, 0, 0, b, 1, 0), LIBUSB_ERROR_PIPE);
    uint8_t buf[LIBUSB_CONTROL_SETUP_SIZE + 10];
    struct libusb_transfer *t = libusb_alloc_transfer(0);
    struct client cc = { 0 };
    libusb_fill_control_setup(buf, 0xC0, 0x10, 0, 0, 1);
    libusb_fill_control_transfer(t, m, buf, client_cb, &cc, 0);
    CHECK_EQ_INT(libusb_submit_transfer(t), 0);
    pump(1, 10);
    CHECK_EQ_INT(cc.by_status[LIBUSB_TRANSFER_STALL], 1);
    /* the recorded motor state comes back as recorded */
    libusb_fill_control_setup(buf, 0xC0, 0x32, 0, 0, 10);
    libusb_fill_control_transfer(t, m, buf, client_cb, &cc, 0);
    CHECK_EQ_INT(libusb_submit_transfer(t), 0);
    pump(1, 10);
    CHECK_EQ_INT(cc.by_status[LIBUSB_TRANSFER_COMPLETED], 1);
    CHECK_EQ_INT(t->actual_length, 10);
    CHECK_EQ_INT((int8_t)libusb_control_transfer_get_data(t)[8], -10);
    libusb_free_transfer(t);
    libusb_close(m);
    libusb_close(h);
    libusb_exit(ctx);
    CHECK_EQ_INT(stat_value("stalls"), 2);
}

static void gone_case(int nested)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.depth_urbs = 6;
    o.gone_urb = 2;
    if (!mkcap(&o, "gone")) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, "0", 0), 0);
    libusb_device_handle *h = open_dev(0x02ae), *m = open_dev(0x02b0);
    if (!h || !m) { CHECK(0); libusb_exit(ctx); return; }
    CHECK_EQ_INT(libusb_claim_interface(h, 0), 0);
    struct client c;
    CHECK_EQ_INT(client_start(&c, h, 0x82, 16, 16, 1920), 0);
    c.stop_nested = nested;
    CHECK_EQ_INT(write_reg(h, 0x06, 2, 1), 10);
    for (int i = 0; i < 20 && c.alive > 0; i++) pump(1, 5);
    CHECK_EQ_INT(c.by_status[LIBUSB_TRANSFER_COMPLETED], 2);
    CHECK_EQ_INT(c.by_status[LIBUSB_TRANSFER_NO_DEVICE] + c.by_status[LIBUSB_TRANSFER_CANCELLED], 14);
    CHECK(c.by_status[LIBUSB_TRANSFER_NO_DEVICE] >= 1);
    CHECK_EQ_INT(c.alive, 0);
    CHECK_EQ_INT(c.bad, 0);
    CHECK_EQ_INT(libusb_submit_transfer(c.x[0]), LIBUSB_ERROR_NO_DEVICE);
    uint8_t rep[512];
    CHECK_EQ_INT(write_reg(h, 0x06, 0, 2), LIBUSB_ERROR_NO_DEVICE);
    CHECK_EQ_INT(libusb_control_transfer(m, 0xC0, 0x32, 0, 0, rep, 10, 0), LIBUSB_ERROR_NO_DEVICE); /* left too */
    CHECK_EQ_INT(libusb_release_interface(h, 0), LIBUSB_ERROR_NO_DEVICE);
    CHECK_EQ_INT(libusb_get_string_descriptor_ascii(h, 3, rep, 64), LIBUSB_ERROR_NO_DEVICE);
    libusb_device **list;
    CHECK_EQ_INT(libusb_get_device_list(ctx, &list), 1); /* only the hub is left */
    c.alive = 0;
    client_stop(&c);
    libusb_close(m);
    libusb_close(h);
    libusb_exit(ctx);
    CHECK_EQ_INT(stat_value("device_gone"), 1);
}

TEST(device_leaves) { gone_case(0); }
TEST(device_leaves_nested_stop) { gone_case(1); }

/* libfreenect_sync's pattern: one thread runs the event loop while another sends commands. */
TEST(steady_state_allocates_nothing)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.depth_urbs = 8;
    if (!mkcap(&o, "alloc")) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, "0", 1), 0);
    libusb_device_handle *h = open_dev(0x02ae), *m = open_dev(0x02b0);
    if (!h || !m) { CHECK(0); libusb_exit(ctx); return; }
    struct client c;
    CHECK_EQ_INT(client_start(&c, h, 0x82, 16, 16, 1920), 0);
    c.wrap = 8 * RPG_PKTS;
    CHECK_EQ_INT(write_reg(h, 0x06, 2, 1), 10);
    pump(2, 1);
    alloc_count_arm();
    const uint16_t p40[] = { 0x40, 0, 0, 0, 0 };
    uint8_t rep[512];
    int good = 0;
    for (int i = 0; i < 100; i++) {
        pump(1, 1);
        good += gm_cmd(h, 0x16, (uint16_t)i, p40, 5, rep) == 8 + RPG_LEN_REG;
        good += libusb_control_transfer(m, 0xC0, 0x32, 0, 0, rep, 10, 0) == 10;
    }
    libusb_cancel_transfer(c.x[3]);
    pump(1, 1);
    alloc_count_disarm();
    CHECK_EQ_INT(alloc_count_allocations(), 0);
    CHECK_EQ_INT(good, 200);
    CHECK(c.callbacks > 100);
    CHECK_EQ_INT(c.bad, 0);
    client_stop(&c);
    libusb_close(m);
    libusb_close(h);
    libusb_exit(ctx);
}

int main(void)
{
    rp_setup("replay-iso");
    RUN(iso_layout_16x16x1920);
    RUN(iso_layout_5x7x2000);
    RUN(iso_layout_3x32x1000_overflow);
    RUN(cancellation);
    RUN(pacing_recorded_vs_speed0);
    RUN(pollfd_client);
    RUN(loop_at_end);
    RUN(stall);
    RUN(device_leaves);
    RUN(device_leaves_nested_stop);
    RUN(steady_state_allocates_nothing);
    int r = test_summary();
    rp_cleanup();
    return r;
}
