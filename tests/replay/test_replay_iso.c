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

/* Depth and video at once, their completions interleaved in the file (both read through the
 * shared ring, which wraps many times over 2 x 300 URBs): every packet of both, in order, intact;
 * with lag > 0 the video stream starts only once depth is that many URBs in, so for a while the
 * two read far apart (the one that cannot share the ring reads through its own window). */
static void two_streams(int lag)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.depth_urbs = o.video_urbs = 300;
    if (!mkcap(&o, "two")) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, "0", 0), 0);
    libusb_device_handle *h = open_dev(0x02ae);
    CHECK(h != NULL);
    if (!h) { libusb_exit(ctx); return; }
    static struct client d, v;
    CHECK_EQ_INT(client_start(&d, h, 0x82, 16, 16, 1920), 0);
    CHECK_EQ_INT(client_start(&v, h, 0x81, 16, 16, 1920), 0);
    int total = o.depth_urbs * RPG_PKTS;
    CHECK_EQ_INT(write_reg(h, 0x06, 2, 1), 10);
    if (lag) for (int i = 0; i < 400 && (int)d.next_g < lag * RPG_PKTS; i++) pump(1, 10);
    CHECK_EQ_INT(write_reg(h, 0x05, 1, 2), 10);
    for (int i = 0; i < 800 && ((int)d.next_g < total || (int)v.next_g < total); i++) pump(1, 10);
    CHECK_EQ_INT(d.bad, 0);
    CHECK_EQ_INT(v.bad, 0);
    CHECK_EQ_INT(d.next_g, total);
    CHECK_EQ_INT(v.next_g, total);
    client_stop(&d);
    client_stop(&v);
    libusb_close(h);
    libusb_exit(ctx);
    CHECK_EQ_INT(stat_value("ep82_packets"), total);
    CHECK_EQ_INT(stat_value("ep81_packets"), total);
}

TEST(two_streams_side_by_side) { two_streams(0); }
TEST(two_streams_far_apart) { two_streams(200); }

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

/* Recorded pace: URBs 2 ms apart, then a 5 s gap before URB 3 (under the 10 s that count as a
 * clock step). Nothing here measures how fast the shim is; only that it does not deliver before
 * the recorded time (lower bounds). */
TEST(pacing_recorded_vs_speed0)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.depth_urbs = 6;
    o.gap_us = 2000;
    o.big_gap_after = 3;
    o.big_gap_us = 5000000ll;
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
    CHECK_EQ_INT(c.callbacks, 3); /* URB 3 is 50 s away at this speed */
    struct timeval tv;
    CHECK_EQ_INT(libusb_get_next_timeout(ctx, &tv), 1);
    CHECK(tv.tv_sec > 45 && tv.tv_sec <= 50);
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

/* ---- damaged, cut, clock-stepped and shrinking captures ---- */

static char logbuf[8192];
static size_t loglen;
static void log_capture(void *c, int level, const char *line, int len)
{
    (void)c; (void)level;
    if (loglen + (size_t)len < sizeof logbuf) { memcpy(logbuf + loglen, line, (size_t)len); loglen += (size_t)len; logbuf[loglen] = 0; }
    fwrite(line, 1, (size_t)len, stderr);
}
static void log_start(void) { loglen = 0; logbuf[0] = 0; avb_log_set_sink(log_capture, NULL); }
static void log_stop(void) { avb_log_set_sink(NULL, NULL); }

/* Offset of the nth (0-based) iso completion record of endpoint ep in the capture, or -1. */
static long iso_record_offset(const char *path, uint8_t ep, int nth)
{
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    long off = 24, found = -1;
    uint8_t h[16 + 64];
    while (found < 0 && fseek(f, off, SEEK_SET) == 0 && fread(h, 1, sizeof h, f) == sizeof h) {
        uint32_t incl = (uint32_t)h[8] | (uint32_t)h[9] << 8 | (uint32_t)h[10] << 16 | (uint32_t)h[11] << 24;
        if (h[16 + 8] == 'C' && h[16 + 9] == 0 && h[16 + 10] == ep && nth-- == 0) found = off;
        off += 16 + (long)incl;
    }
    fclose(f);
    return found;
}

static int patch(const char *path, long off, const void *bytes, size_t n)
{
    FILE *f = fopen(path, "r+b");
    if (!f) return -1;
    int r = fseek(f, off, SEEK_SET) == 0 && fwrite(bytes, 1, n, f) == n ? 0 : -1;
    fclose(f);
    return r;
}

/* Streams every depth URB of the open replay (start register, pump until done or limit). */
static int stream_all(struct client *c, libusb_device_handle *h, int want, int rounds)
{
    CHECK_EQ_INT(client_start(c, h, 0x82, 4, 16, 1920), 0);
    CHECK_EQ_INT(write_reg(h, 0x06, 2, 1), 10);
    for (int i = 0; i < rounds && c->callbacks < want; i++) pump(1, 10);
    return c->callbacks;
}

/* A recording cut off in its last record (a crash while recording): the intact records replay,
 * with a warning naming the record and its offset (the whole capture used to be refused). */
TEST(cut_off_capture_replays_the_intact_part)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.depth_urbs = 8;
    o.video_urbs = 0;
    if (!mkcap(&o, "cut")) { CHECK(0); return; }
    long last = iso_record_offset(cap, 0x82, 7);
    CHECK(last > 0);
    CHECK_EQ_INT(truncate(cap, last + 100), 0);
    log_start();
    int r = start(cap, "0", 0);
    log_stop();
    CHECK_EQ_INT(r, 0);
    char want[128];
    snprintf(want, sizeof want, "at offset %ld: truncated record", last);
    CHECK(strstr(logbuf, want) != NULL);
    CHECK(strstr(logbuf, "the rest of the file (100 bytes) is unusable") != NULL);
    if (r) return;
    libusb_device_handle *h = open_dev(0x02ae);
    if (!h) { CHECK(0); libusb_exit(ctx); return; }
    struct client c;
    CHECK_EQ_INT(stream_all(&c, h, 7, 100), 7);
    CHECK_EQ_INT(c.bad, 0);
    client_stop(&c);
    libusb_close(h);
    libusb_exit(ctx);
    CHECK_EQ_INT(stat_value("ep82_packets"), 7 * RPG_PKTS);
}

/* A damaged record header inside the capture (incl_len bit-flipped): reported by record and offset,
 * the reader resynchronises on the next intact record and everything else replays. */
TEST(damaged_record_inside_is_skipped)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.depth_urbs = 8;
    o.video_urbs = 0;
    if (!mkcap(&o, "damaged")) { CHECK(0); return; }
    long at = iso_record_offset(cap, 0x82, 3);
    CHECK(at > 0);
    const uint8_t bad_len[4] = { 0x00, 0xFF, 0xFF, 0x7F };
    CHECK_EQ_INT(patch(cap, at + 8, bad_len, 4), 0);
    log_start();
    int r = start(cap, "0", 0);
    log_stop();
    CHECK_EQ_INT(r, 0);
    char want[128];
    snprintf(want, sizeof want, "at offset %ld: truncated record: incl_len 2147483392", at);
    CHECK(strstr(logbuf, want) != NULL);
    CHECK(strstr(logbuf, "damaged bytes skipped, going on at offset") != NULL);
    if (r) return;
    libusb_device_handle *h = open_dev(0x02ae);
    if (!h) { CHECK(0); libusb_exit(ctx); return; }
    struct client c;
    CHECK_EQ_INT(stream_all(&c, h, 7, 100), 7);
    client_stop(&c);
    libusb_close(h);
    libusb_exit(ctx);
    CHECK_EQ_INT(stat_value("ep82_packets"), 7 * RPG_PKTS); /* all but the damaged URB */
}

/* The recording host's clock stepped 10^6 s forward between two URBs: at recorded pace the stream
 * used to wait 11.6 days (exit status 0, no message); the step is bridged with a warning. A
 * crafted timestamp near the s64 limit is a step too (and no signed overflow, under UBSan). */
TEST(clock_step_is_bridged)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.depth_urbs = 6;
    o.video_urbs = 0;
    o.big_gap_after = 3;
    o.big_gap_us = 1000000ll * 1000000ll;
    if (!mkcap(&o, "clockstep")) { CHECK(0); return; }
    long at = iso_record_offset(cap, 0x82, 3);
    log_start();
    int r = start(cap, "1", 0);
    log_stop();
    CHECK_EQ_INT(r, 0);
    char want[160];
    snprintf(want, sizeof want, "at offset %ld: endpoint 0x82 timestamp jumps by +1000000.0", at);
    CHECK(strstr(logbuf, want) != NULL);
    if (r) return;
    libusb_device_handle *h = open_dev(0x02ae);
    if (!h) { CHECK(0); libusb_exit(ctx); return; }
    struct client c;
    uint64_t t0 = avb_now_ns();
    CHECK_EQ_INT(stream_all(&c, h, 6, 200), 6);
    NOTE("6 URBs across the step in %.1f ms", (double)(avb_now_ns() - t0) / 1e6);
    client_stop(&c);
    libusb_close(h);
    libusb_exit(ctx);

    /* usbmon's s64 ts_sec of URB 4 set to 2^62 */
    o.big_gap_after = -1;
    if (!mkcap(&o, "crafted")) { CHECK(0); return; }
    at = iso_record_offset(cap, 0x82, 4);
    const uint8_t big[8] = { 0, 0, 0, 0, 0, 0, 0, 0x40 };
    CHECK_EQ_INT(patch(cap, at + 16 + 16, big, 8), 0);
    log_start();
    r = start(cap, "1", 0);
    log_stop();
    CHECK_EQ_INT(r, 0);
    CHECK(strstr(logbuf, "timestamp jumps by") != NULL);
    if (r) return;
    h = open_dev(0x02ae);
    if (!h) { CHECK(0); libusb_exit(ctx); return; }
    CHECK_EQ_INT(stream_all(&c, h, 6, 200), 6);
    client_stop(&c);
    libusb_close(h);
    libusb_exit(ctx);
}

/* Another program truncates the capture while it streams: the shim used to die of SIGBUS on the
 * mapping; now the stream ends at the first packet no longer in the file, with a warning, and the
 * client sees a device gone idle (transfers pending, no error). */
TEST(capture_shrinking_while_replayed)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.depth_urbs = 64;
    o.video_urbs = 0;
    if (!mkcap(&o, "shrink")) { CHECK(0); return; }
    long cut = iso_record_offset(cap, 0x82, 40);
    CHECK(cut > 0);
    log_start();
    CHECK_EQ_INT(start(cap, "0.5", 0), 0); /* 4 ms per URB */
    libusb_device_handle *h = open_dev(0x02ae);
    if (!h) { CHECK(0); log_stop(); libusb_exit(ctx); return; }
    struct client c;
    stream_all(&c, h, 8, 100);
    CHECK(c.callbacks >= 8 && c.callbacks < 40);
    CHECK_EQ_INT(truncate(cap, 24), 0); /* the whole body gone */
    for (int i = 0; i < 100 && !strstr(logbuf, "shrank"); i++) pump(1, 10);
    int got = c.callbacks;
    pump(5, 10);
    log_stop();
    NOTE("%d URBs delivered before the shrink showed", got);
    CHECK(strstr(logbuf, "the file shrank while being replayed: record") != NULL);
    CHECK(strstr(logbuf, "as if the device went idle") != NULL);
    CHECK_EQ_INT(c.callbacks, got); /* idle: nothing more */
    CHECK(got < 64);
    CHECK_EQ_INT(c.bad, 0);
    client_stop(&c);
    libusb_close(h);
    libusb_exit(ctx);
}

/* The same with both streams at SPEED=0, so every pass reads its packets ahead straight into the
 * transfers (preadv) and through the shared ring: after the cut, whatever was already read is
 * delivered intact, then each stream ends at its first packet no longer in the file. */
TEST(capture_shrinking_under_read_ahead)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.depth_urbs = o.video_urbs = 300;
    if (!mkcap(&o, "shrink2")) { CHECK(0); return; }
    log_start();
    CHECK_EQ_INT(start(cap, "0", 0), 0);
    libusb_device_handle *h = open_dev(0x02ae);
    if (!h) { CHECK(0); log_stop(); libusb_exit(ctx); return; }
    static struct client d, v;
    CHECK_EQ_INT(client_start(&d, h, 0x82, 16, 16, 1920), 0);
    CHECK_EQ_INT(client_start(&v, h, 0x81, 16, 16, 1920), 0);
    CHECK_EQ_INT(write_reg(h, 0x06, 2, 1), 10);
    CHECK_EQ_INT(write_reg(h, 0x05, 1, 2), 10);
    pump(3, 10);
    CHECK(d.callbacks >= 16 && v.callbacks >= 16);
    CHECK_EQ_INT(truncate(cap, 24), 0);
    for (int i = 0; i < 200 && !strstr(logbuf, "shrank"); i++) pump(1, 10);
    pump(3, 10);
    int got_d = d.callbacks, got_v = v.callbacks;
    pump(5, 10);
    log_stop();
    NOTE("%d + %d URBs delivered before the shrink showed", got_d, got_v);
    CHECK(strstr(logbuf, "the file shrank while being replayed: record") != NULL);
    CHECK_EQ_INT(d.callbacks, got_d); /* idle: nothing more */
    CHECK_EQ_INT(v.callbacks, got_v);
    CHECK(got_d < 300 && got_v < 300);
    CHECK_EQ_INT(d.bad, 0);
    CHECK_EQ_INT(v.bad, 0);
    client_stop(&d);
    client_stop(&v);
    libusb_close(h);
    libusb_exit(ctx);
}

int main(void)
{
    rp_setup("replay-iso");
    RUN(iso_layout_16x16x1920);
    RUN(iso_layout_5x7x2000);
    RUN(iso_layout_3x32x1000_overflow);
    RUN(two_streams_side_by_side);
    RUN(two_streams_far_apart);
    RUN(cancellation);
    RUN(pacing_recorded_vs_speed0);
    RUN(pollfd_client);
    RUN(loop_at_end);
    RUN(stall);
    RUN(device_leaves);
    RUN(device_leaves_nested_stop);
    RUN(steady_state_allocates_nothing);
    RUN(cut_off_capture_replays_the_intact_part);
    RUN(damaged_record_inside_is_skipped);
    RUN(clock_step_is_bridged);
    RUN(capture_shrinking_while_replayed);
    RUN(capture_shrinking_under_read_ahead);
    int r = test_summary();
    rp_cleanup();
    return r;
}
