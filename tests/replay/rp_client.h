/* SPDX-License-Identifier: Apache-2.0 */
/* rp_client.h — shared helpers of the replay shim tests (test_replay_ctl, test_replay_iso): make a
 * trap capture (rp_gen), (re)start the shim on it with SPEED/LOOP/STATS, read the stats file, open
 * a device, send GM commands, and an iso client in libfreenect's style that checks every delivered
 * packet against the rp_gen pattern. */
#ifndef AVB_RP_CLIENT_H
#define AVB_RP_CLIENT_H
#include <libusb.h>
#include <stdint.h>
#include "rp_gen.h"

extern char rp_dir[256], cap[320], stats[320];
extern libusb_context *ctx;

/* An iso client: resubmits from its callback (unless resubmit = 0), counts statuses, checks bytes;
 * stop_nested: on NO_DEVICE, cancel all and loop handle_events inside the callback (libfreenect). */
struct client {
    int n_xfers, n_pkts, slot, resubmit, resubmit_err, callbacks, by_status[8], bad, stop_nested;
    uint32_t next_g;     /* expected global index of the next packet */
    uint32_t wrap;       /* with a looping replay: the pattern restarts after this many packets */
    uint8_t ep;
    struct libusb_transfer *x[32];
    uint8_t *buf;
    int alive;
    uint64_t t_cb[64];
};


/* Writes the capture rp_dir/NAME.pcap (its path in cap), or returns NULL. */
const char *mkcap(const struct rpg_opts *o, const char *name);
/* Sets AVATARBOX_REPLAY* (speed NULL = default, stats in rp_dir) and calls libusb_init(&ctx). */
int start(const char *path, const char *speed, int loop);
long stat_value(const char *key);           /* -1 when absent */
libusb_device_handle *open_dev(uint16_t pid);
int gm_cmd(libusb_device_handle *h, uint16_t cmd, uint16_t tag, const uint16_t *pl, int nw, uint8_t *rep);
int write_reg(libusb_device_handle *h, uint16_t reg, uint16_t val, uint16_t tag);
void client_cb(struct libusb_transfer *t);
int client_start(struct client *c, libusb_device_handle *h, uint8_t ep, int n_xfers, int n_pkts, int slot);
int client_stop(struct client *c);          /* returns the handle_events calls it needed */
void pump(int calls, int ms);               /* calls x handle_events_timeout(ms) */
/* Creates rp_dir (per process: the suite may run concurrently); rp_cleanup removes it. */
void rp_setup(const char *name);
void rp_cleanup(void);
#endif
