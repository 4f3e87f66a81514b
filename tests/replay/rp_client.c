/* SPDX-License-Identifier: Apache-2.0 */
/* rp_client.c — see rp_client.h. */
#include "rp_client.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "core/bytes.h"
#include "core/clock.h"

char rp_dir[256], cap[320], stats[320];
libusb_context *ctx;

const char *mkcap(const struct rpg_opts *o, const char *name)
{
    snprintf(cap, sizeof cap, "%s/%s.pcap", rp_dir, name);
    if (rpg_write(cap, o) != 0) { printf("# cannot write %s\n", cap); return NULL; }
    return cap;
}

int start(const char *path, const char *speed, int loop)
{
    setenv("AVATARBOX_REPLAY", path, 1);
    if (speed) setenv("AVATARBOX_REPLAY_SPEED", speed, 1); else unsetenv("AVATARBOX_REPLAY_SPEED");
    setenv("AVATARBOX_REPLAY_LOOP", loop ? "1" : "0", 1);
    snprintf(stats, sizeof stats, "%s/stats.txt", rp_dir);
    unlink(stats);
    setenv("AVATARBOX_REPLAY_STATS", stats, 1);
    return libusb_init(&ctx);
}

long stat_value(const char *key)
{
    FILE *f = fopen(stats, "r");
    char line[1200], k[64];
    long v, r = -1;
    if (!f) return -1;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "%63s %ld", k, &v) == 2 && !strcmp(k, key)) r = v;
    fclose(f);
    return r;
}

libusb_device_handle *open_dev(uint16_t pid)
{
    libusb_device **list;
    ssize_t n = libusb_get_device_list(ctx, &list);
    libusb_device_handle *h = NULL;
    for (ssize_t i = 0; i < n; i++) {
        struct libusb_device_descriptor d;
        libusb_get_device_descriptor(list[i], &d);
        if (d.idVendor == 0x045e && d.idProduct == pid && libusb_open(list[i], &h) == 0) break;
    }
    libusb_free_device_list(list, 1);
    return h;
}

/* Sends a GM command and reads the reply into rep; returns the reply length or a libusb error. */
int gm_cmd(libusb_device_handle *h, uint16_t cmd, uint16_t tag, const uint16_t *pl, int nw, uint8_t *rep)
{
    uint8_t out[64];
    out[0] = 'G'; out[1] = 'M'; out[2] = (uint8_t)nw; out[3] = 0;
    avb_put_le16(out + 4, cmd);
    avb_put_le16(out + 6, tag);
    for (int i = 0; i < nw; i++) avb_put_le16(out + 8 + 2 * i, pl[i]);
    int r = libusb_control_transfer(h, 0x40, 0, 0, 0, out, (uint16_t)(8 + 2 * nw), 0);
    if (r != 8 + 2 * nw) return r < 0 ? r : -1000;
    return libusb_control_transfer(h, 0xC0, 0, 0, 0, rep, 512, 0);
}

int write_reg(libusb_device_handle *h, uint16_t reg, uint16_t val, uint16_t tag)
{
    uint8_t rep[512];
    const uint16_t pl[2] = { reg, val };
    return gm_cmd(h, 0x03, tag, pl, 2, rep);
}

void client_cb(struct libusb_transfer *t)
{
    struct client *c = t->user_data;
    if (c->callbacks < 64) c->t_cb[c->callbacks] = avb_now_ns();
    c->callbacks++;
    c->by_status[t->status & 7]++;
    c->alive--;
    if (t->status == LIBUSB_TRANSFER_COMPLETED || t->status == LIBUSB_TRANSFER_STALL) {
        int sum = 0;
        for (int i = 0; i < t->num_iso_packets; i++) {
            struct libusb_iso_packet_descriptor *d = &t->iso_packet_desc[i];
            const uint8_t *p = t->buffer + (size_t)i * (size_t)c->slot;
            if (c->wrap && c->next_g == c->wrap) c->next_g = 0;
            sum += (int)d->actual_length;
            if (t->status == LIBUSB_TRANSFER_STALL) {
                if (d->actual_length != 0 || d->status != LIBUSB_TRANSFER_STALL) c->bad++;
                c->next_g++;
                continue;
            }
            uint32_t want = rpg_pkt_len(c->next_g);
            if (want > (uint32_t)c->slot) {
                if (d->status != LIBUSB_TRANSFER_OVERFLOW || d->actual_length != (unsigned)c->slot) c->bad++;
            } else if (rpg_check_pkt(c->ep, c->next_g, p, d->actual_length) || d->status != LIBUSB_TRANSFER_COMPLETED) {
                if (c->bad < 3) printf("#   packet g=%u: len %u want %u status %d\n", c->next_g, d->actual_length, want, d->status);
                c->bad++;
            }
            c->next_g++;
        }
        if (sum != t->actual_length) c->bad++;
    }
    if (t->status == LIBUSB_TRANSFER_NO_DEVICE && c->stop_nested) {
        /* libfreenect's fnusb_stop_iso from inside the callback: cancel all, loop until all called back */
        c->stop_nested = 0;
        for (int i = 0; i < c->n_xfers; i++) libusb_cancel_transfer(c->x[i]);
        int guard = 0;
        while (c->alive > 0 && guard++ < 100) libusb_handle_events(ctx);
        return;
    }
    if (c->resubmit && (t->status == LIBUSB_TRANSFER_COMPLETED || t->status == LIBUSB_TRANSFER_STALL)) {
        int r = libusb_submit_transfer(t);
        if (r == 0) c->alive++;
        else c->resubmit_err = r;
    }
}

int client_start(struct client *c, libusb_device_handle *h, uint8_t ep, int n_xfers, int n_pkts, int slot)
{
    memset(c, 0, sizeof *c);
    c->ep = ep; c->n_xfers = n_xfers; c->n_pkts = n_pkts; c->slot = slot; c->resubmit = 1;
    c->buf = calloc((size_t)n_xfers, (size_t)(n_pkts * slot));
    for (int i = 0; i < n_xfers; i++) {
        c->x[i] = libusb_alloc_transfer(n_pkts);
        libusb_fill_iso_transfer(c->x[i], h, ep, c->buf + (size_t)i * (size_t)(n_pkts * slot), n_pkts * slot,
                                 n_pkts, client_cb, c, 0);
        libusb_set_iso_packet_lengths(c->x[i], (unsigned)slot);
        if (libusb_submit_transfer(c->x[i]) != 0) return -1;
        c->alive++;
    }
    return 0;
}

/* Cancels everything and handles events until every transfer called back (libfreenect's stop). */
int client_stop(struct client *c)
{
    c->resubmit = 0;
    for (int i = 0; i < c->n_xfers; i++) libusb_cancel_transfer(c->x[i]);
    int calls = 0;
    while (c->alive > 0 && calls < 50) { libusb_handle_events(ctx); calls++; }
    for (int i = 0; i < c->n_xfers; i++) libusb_free_transfer(c->x[i]);
    free(c->buf);
    return calls;
}

void pump(int calls, int ms)
{
    for (int i = 0; i < calls; i++) {
        struct timeval tv = { 0, ms * 1000 };
        libusb_handle_events_timeout(ctx, &tv);
    }
}


void rp_setup(const char *name)
{
    snprintf(rp_dir, sizeof rp_dir, "build/tests/%s.%d", name, (int)getpid());
    mkdir("build/tests", 0755);
    mkdir(rp_dir, 0755);
}

void rp_cleanup(void)
{
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", rp_dir);
    if (!getenv("KEEP") && system(cmd) != 0) printf("# could not remove %s\n", rp_dir);
}
