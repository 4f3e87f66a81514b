/* SPDX-License-Identifier: Apache-2.0 */
/* bench_replay.c — replay throughput at AVATARBOX_REPLAY_SPEED=0: a 60-frame depth + Bayer capture
 * (cap_synth) streamed through the shim's libusb API the way libfreenect does it (16 x 16 x 1920
 * transfers per endpoint, resubmitted from the callback), against a peer doing the minimum the
 * same run: reading the capture with cap_pcap_next and copying every packet into a slot buffer.
 * Prints figures only (never asserts timing). Run: make bench (or build/bench/bench_replay). */
#include <libusb.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "capture/cap_synth.h"
#include "core/clock.h"

#define FRAMES 60

static int frames(void *ctx, enum cap_stream s, uint32_t i, uint8_t *dst, size_t len)
{
    (void)ctx; (void)s;
    memset(dst, (int)(i * 37), len);
    return 0;
}

static long packets, bytes;
static int run = 1;
static void cb(struct libusb_transfer *t)
{
    for (int i = 0; i < t->num_iso_packets; i++) { packets++; bytes += t->iso_packet_desc[i].actual_length; }
    if (run && t->status == LIBUSB_TRANSFER_COMPLETED) libusb_submit_transfer(t);
}

static int gm_write(libusb_device_handle *h, uint16_t reg, uint16_t val, uint16_t tag)
{
    uint8_t out[12] = { 'G', 'M', 2, 0, 3, 0, (uint8_t)tag, 0, (uint8_t)reg, (uint8_t)(reg >> 8), (uint8_t)val, 0 }, in[512];
    libusb_control_transfer(h, 0x40, 0, 0, 0, out, 12, 0);
    return libusb_control_transfer(h, 0xC0, 0, 0, 0, in, 512, 0);
}

int main(void)
{
    char dir[64], cap[128];
    snprintf(dir, sizeof dir, "build/bench/replay.%d", (int)getpid());
    mkdir(dir, 0755);
    snprintf(cap, sizeof cap, "%s/b.pcap", dir);
    struct cap_synth_config c;
    cap_synth_defaults(&c);
    c.depth_frames = c.video_frames = FRAMES;
    struct cap_writer *w;
    struct cap_synth_report rep;
    if (cap_pcap_create(cap, 0, &w) || cap_synth_run(&c, frames, NULL, w, NULL, NULL, &rep) || cap_pcap_finish(w)) return 1;

    /* peer: parse + copy (second pass timed: the first one warms the page cache and the mapping) */
    static uint8_t slot[1920];
    long pk = 0, by = 0;
    uint64_t t0 = 0;
    struct cap_reader *r;
    for (int pass = 0; pass < 2; pass++) {
    pk = by = 0;
    t0 = avb_now_ns();
    if (cap_pcap_open(cap, &r)) return 1;
    struct usb_event ev;
    while (cap_pcap_next(r, &ev) == 1)
        if (ev.xfer_type == USB_XFER_ISO && ev.type == 'C')
            for (uint32_t i = 0; i < ev.n_iso; i++) {
                uint32_t n = ev.iso[i].length;
                if (n > sizeof slot) n = sizeof slot;
                if (n) memcpy(slot, ev.data + ev.iso[i].offset, n);
                pk++; by += n;
            }
    cap_pcap_close(r);
    }
    double peer_s = (double)(avb_now_ns() - t0) / 1e9;

    /* shim */
    setenv("AVATARBOX_REPLAY", cap, 1);
    setenv("AVATARBOX_REPLAY_SPEED", "0", 1);
    unsetenv("AVATARBOX_REPLAY_LOOP");
    libusb_context *ctx;
    uint64_t ti = avb_now_ns();
    if (libusb_init(&ctx)) return 1;
    double index_s = (double)(avb_now_ns() - ti) / 1e9;
    libusb_device **list;
    ssize_t nd = libusb_get_device_list(ctx, &list);
    libusb_device_handle *h = NULL;
    for (ssize_t i = 0; i < nd; i++) {
        struct libusb_device_descriptor d;
        libusb_get_device_descriptor(list[i], &d);
        if (d.idProduct == 0x02ae) libusb_open(list[i], &h);
    }
    if (!h) return 1;
    static uint8_t buf[2][16][16 * 1920];
    struct libusb_transfer *x[2][16];
    for (int e = 0; e < 2; e++)
        for (int i = 0; i < 16; i++) {
            x[e][i] = libusb_alloc_transfer(16);
            libusb_fill_iso_transfer(x[e][i], h, e ? 0x81 : 0x82, buf[e][i], 16 * 1920, 16, cb, NULL, 0);
            libusb_set_iso_packet_lengths(x[e][i], 1920);
            libusb_submit_transfer(x[e][i]);
        }
    t0 = avb_now_ns();
    gm_write(h, 0x06, 2, 1);
    gm_write(h, 0x05, 1, 2);
    long last = -1;
    while (packets != last) { /* until the capture is used up */
        last = packets;
        struct timeval tv = { 0, 2000 };
        for (int k = 0; k < 4; k++) libusb_handle_events_timeout(ctx, &tv);
    }
    double shim_s = (double)(avb_now_ns() - t0) / 1e9;
    run = 0;
    for (int e = 0; e < 2; e++) for (int i = 0; i < 16; i++) libusb_cancel_transfer(x[e][i]);
    libusb_handle_events(ctx);
    for (int e = 0; e < 2; e++) for (int i = 0; i < 16; i++) libusb_free_transfer(x[e][i]);
    libusb_close(h);
    libusb_exit(ctx);
    printf("capture: %d depth + %d Bayer frames, %ld iso packets, %.1f MB\n", FRAMES, FRAMES, pk, (double)by / 1e6);
    printf("peer (cap_pcap_next + memcpy): %.1f ms, %.2f Mpackets/s, %.0f MB/s\n", peer_s * 1e3, (double)pk / peer_s / 1e6,
           (double)by / peer_s / 1e6);
    printf("shim (libusb API, 2 x 16 x 16 x 1920, SPEED=0): %.1f ms, %.2f Mpackets/s, %.0f MB/s, %.0f frame pairs/s "
           "(%ld packets delivered)\n", shim_s * 1e3, (double)packets / shim_s / 1e6, (double)bytes / shim_s / 1e6,
           FRAMES / shim_s, packets);
    printf("shim libusb_init (map + index the capture): %.1f ms\n", index_s * 1e3);
    char cmd[96];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : 1;
}
