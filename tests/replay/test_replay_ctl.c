/* SPDX-License-Identifier: Apache-2.0 */
/* test_replay_ctl.c — the replay shim (linked in) on rp_gen trap captures, control side:
 * enumeration, inferred devices, usbmon0 noise, GM matching and tag rewriting, threads, error
 * messages. The iso side is test_replay_iso.c. */
#include <errno.h>
#include <libusb.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "core/clock.h"
#include "core/log.h"
#include "rp_client.h"
#include "../support/test.h"

TEST(enumeration)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    if (!mkcap(&o, "enum")) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, "0", 0), 0);
    libusb_device **list;
    ssize_t n = libusb_get_device_list(ctx, &list);
    CHECK_EQ_INT(n, 4); /* root hub, the Kinect's hub, motor, camera */
    libusb_device *cam = NULL, *mot = NULL, *hub = NULL, *root = NULL;
    for (ssize_t i = 0; i < n; i++) {
        struct libusb_device_descriptor d;
        CHECK_EQ_INT(libusb_get_device_descriptor(list[i], &d), 0);
        if (d.idProduct == 0x02ae) cam = list[i];
        if (d.idProduct == 0x02b0) mot = list[i];
        if (d.bDeviceClass == LIBUSB_CLASS_HUB) *(libusb_get_parent(list[i]) ? &hub : &root) = list[i];
    }
    CHECK(cam && mot && hub && root);
    if (!cam || !mot || !hub || !root) return;
    CHECK(libusb_get_parent(hub) == root);
    CHECK_EQ_INT(libusb_get_device_address(root), 1);
    struct libusb_device_descriptor d;
    libusb_get_device_descriptor(cam, &d);
    CHECK_EQ_INT(d.bcdDevice, 0x010B);
    CHECK(d.iSerialNumber != 0);
    CHECK_EQ_INT(libusb_get_bus_number(cam), RPG_BUS);
    CHECK_EQ_INT(libusb_get_device_address(cam), RPG_CAM);
    CHECK_EQ_INT(libusb_get_device_address(mot), RPG_MOTOR);
    CHECK(libusb_get_parent(cam) == hub && libusb_get_parent(mot) == hub && libusb_get_parent(root) == NULL);
    uint8_t ports[7];
    CHECK_EQ_INT(libusb_get_port_numbers(cam, ports, 7), 2);
    CHECK(ports[0] == libusb_get_port_number(hub) && ports[1] == libusb_get_port_number(cam));
    CHECK(libusb_get_port_number(cam) != libusb_get_port_number(mot));
    CHECK_EQ_INT(libusb_get_port_numbers(cam, ports, 1), LIBUSB_ERROR_OVERFLOW);
    CHECK_EQ_INT(libusb_get_port_numbers(root, ports, 7), 0);
    CHECK_EQ_INT(libusb_get_max_iso_packet_size(cam, 0x82), 1920);
    CHECK_EQ_INT(libusb_get_max_iso_packet_size(cam, 0x81), 1920);
    CHECK_EQ_INT(libusb_get_max_iso_packet_size(cam, 0x83), LIBUSB_ERROR_NOT_FOUND);
    struct libusb_config_descriptor *cfg;
    CHECK_EQ_INT(libusb_get_active_config_descriptor(cam, &cfg), 0);
    CHECK_EQ_INT(cfg->bNumInterfaces, 1);
    CHECK_EQ_INT(cfg->interface[0].altsetting[0].bNumEndpoints, 2);
    libusb_free_config_descriptor(cfg);
    libusb_device_handle *h;
    CHECK_EQ_INT(libusb_open(cam, &h), 0);
    unsigned char s[256];
    CHECK_EQ_INT(libusb_get_string_descriptor_ascii(h, d.iSerialNumber, s, sizeof s), (int)strlen(RPG_SERIAL));
    CHECK(!strcmp((char *)s, RPG_SERIAL));
    CHECK_EQ_INT(libusb_get_string_descriptor_ascii(h, 2, s, sizeof s), 15);
    CHECK(!strcmp((char *)s, "Xbox NUI Camera"));
    CHECK_EQ_INT(libusb_kernel_driver_active(h, 0), 0);
    CHECK_EQ_INT(libusb_claim_interface(h, 0), 0);
    CHECK_EQ_INT(libusb_claim_interface(h, 1), LIBUSB_ERROR_NOT_FOUND);
    uint8_t dd[18];
    CHECK_EQ_INT(libusb_control_transfer(h, 0x80, 6, 0x0100, 0, dd, 18, 0), 18);
    CHECK(dd[12] == 0x0B && dd[13] == 0x01);
    CHECK_EQ_INT(libusb_release_interface(h, 0), 0);
    libusb_close(h);
    CHECK(!strcmp(libusb_error_name(LIBUSB_ERROR_NO_DEVICE), "LIBUSB_ERROR_NO_DEVICE"));
    libusb_free_device_list(list, 1);
    libusb_exit(ctx);
}

TEST(inferred_devices)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.descriptors = 0;
    o.motor = 0;
    if (!mkcap(&o, "nodesc")) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, "0", 0), 0);
    libusb_device_handle *cam = open_dev(0x02ae), *mot = open_dev(0x02b0);
    CHECK(cam != NULL);
    CHECK(mot != NULL); /* a 1414 always has a motor: synthesised */
    if (cam) {
        struct libusb_device_descriptor d;
        libusb_get_device_descriptor(libusb_get_device(cam), &d);
        CHECK_EQ_INT(d.bcdDevice, 0x010B);
        unsigned char s[64];
        CHECK(libusb_get_string_descriptor_ascii(cam, d.iSerialNumber, s, sizeof s) == 16);
        CHECK_EQ_INT(libusb_get_max_iso_packet_size(libusb_get_device(cam), 0x82), 1920);
        libusb_close(cam);
    }
    if (mot) {
        uint8_t st[10];
        CHECK_EQ_INT(libusb_control_transfer(mot, 0x40, 0x31, (uint16_t)(int16_t)-20, 0, NULL, 0, 0), 0);
        CHECK_EQ_INT(libusb_control_transfer(mot, 0xC0, 0x32, 0, 0, st, 10, 0), 10);
        CHECK_EQ_INT((int8_t)st[8], -20); /* the default state reports the last tilt */
        CHECK_EQ_INT(st[4] << 8 | st[5], 819);
        libusb_close(mot);
    }
    libusb_exit(ctx);
}

/* What a usbmon0 capture of a real bus adds must not disturb the replay. */
TEST(real_capture_noise)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.noise = 1;
    o.depth_urbs = 6;
    if (!mkcap(&o, "noise")) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, "0", 0), 0);
    libusb_device **list;
    ssize_t n = libusb_get_device_list(ctx, &list);
    int buses[3] = { 0, 0, 0 }, addr0 = 0, kinect = 0;
    for (ssize_t i = 0; i < n; i++) {
        uint8_t b = libusb_get_bus_number(list[i]);
        struct libusb_device_descriptor d;
        libusb_get_device_descriptor(list[i], &d);
        kinect += d.idVendor == 0x045e;
        if (b < 3) buses[b]++;
        addr0 |= libusb_get_device_address(list[i]) == 0;
    }
    CHECK_EQ_INT(buses[1], 6); /* root hub, Kinect hub, mouse (addr 2), motor, camera, device 7 ('E') */
    CHECK_EQ_INT(buses[2], 2); /* hub, mouse */
    CHECK(!addr0);
    CHECK_EQ_INT(kinect, 2); /* the mouse is not taken for a Kinect audio device */
    libusb_device_handle *h = open_dev(0x02ae);
    if (!h) { CHECK(0); libusb_exit(ctx); return; }
    struct client c;
    CHECK_EQ_INT(client_start(&c, h, 0x82, 16, 16, 1920), 0);
    CHECK_EQ_INT(write_reg(h, 0x06, 2, 1), 10);
    for (int i = 0; i < 20 && c.callbacks < 6; i++) pump(1, 5);
    CHECK_EQ_INT(c.callbacks, 6);
    CHECK_EQ_INT(c.bad, 0);
    client_stop(&c);
    libusb_close(h);
    libusb_exit(ctx);
    CHECK_EQ_INT(stat_value("ep82_packets"), 6 * RPG_PKTS);
}

TEST(gm_matching_and_tags)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    if (!mkcap(&o, "gm")) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, "0", 0), 0);
    libusb_device_handle *h = open_dev(0x02ae);
    CHECK(h != NULL);
    if (!h) { libusb_exit(ctx); return; }
    uint8_t rep[512];
    const uint16_t p41[] = { 0x41, 0, 0, 0, 0 }, p40[] = { 0x40, 0, 0, 0, 0 }, p00[] = { 0, 0, 0, 0, 0 },
                   p55[] = { 0x55, 0, 0, 0, 0 }, rd[] = { RPG_REG_READ };
    /* libfreenect 0.5.3 sends resolution 0 / fps 0; the capture has 1 / 30: matched by parameter id */
    CHECK_EQ_INT(gm_cmd(h, 0x16, 9, p41, 5, rep), 8 + RPG_LEN_PAD);
    CHECK(rep[0] == 'R' && rep[1] == 'B' && rep[4] == 0x16 && rep[6] == 9 && rep[7] == 0);
    CHECK_EQ_INT(rep[8 + 5], (uint8_t)(0x16 + 5 * 3)); /* recorded payload byte */
    CHECK_EQ_INT(gm_cmd(h, 0x04, 0x1234, p00, 5, rep), 8 + RPG_LEN_FIXED);
    CHECK(rep[6] == 0x34 && rep[7] == 0x12);
    CHECK_EQ_INT(gm_cmd(h, 0x16, 11, p40, 5, rep), 8 + RPG_LEN_REG);
    CHECK_EQ_INT(rep[6], 11);
    CHECK_EQ_INT(gm_cmd(h, 0x16, 12, p00, 5, rep), 8 + RPG_LEN_SHIFT);
    CHECK_EQ_INT(gm_cmd(h, 0x02, 13, rd, 1, rep), 12);
    CHECK_EQ_INT(rep[10] | rep[11] << 8, RPG_REG_VALUE);
    /* a register never recorded is still acknowledged, with the request's tag */
    CHECK_EQ_INT(write_reg(h, 0x1FF, 7, 300), 10);
    CHECK(rep[0] == 'R');
    uint8_t r2[512];
    const uint16_t wr[2] = { 0x1FF, 7 };
    CHECK_EQ_INT(gm_cmd(h, 0x03, 301, wr, 2, r2), 10);
    CHECK(r2[4] == 3 && (r2[6] | r2[7] << 8) == 301 && r2[8] == 0 && r2[9] == 0);
    /* an unknown parameter: the OUT goes through, the reply read stalls (never a 0/512 loop) */
    CHECK_EQ_INT(gm_cmd(h, 0x16, 14, p55, 5, rep), LIBUSB_ERROR_PIPE);
    CHECK_EQ_INT(libusb_control_transfer(h, 0xC0, 0, 0, 0, rep, 512, 0), 0); /* nothing pending: not ready */
    /* repeated commands keep answering (the last recorded one) */
    CHECK_EQ_INT(gm_cmd(h, 0x16, 15, p41, 5, rep), 8 + RPG_LEN_PAD);
    CHECK_EQ_INT(rep[6], 15);
    libusb_close(h);
    libusb_exit(ctx);
    CHECK_EQ_INT(stat_value("gm_unmatched"), 1);
    CHECK_EQ_INT(stat_value("gm_matched"), 8);
}

struct cmd_thread { libusb_device_handle *h, *m; int ok, bad; };

static void *cmd_main(void *arg)
{
    struct cmd_thread *t = arg;
    const uint16_t p40[] = { 0x40, 0, 0, 0, 0 };
    uint8_t rep[512], st[10];
    for (int i = 0; i < 300; i++) {
        int n = gm_cmd(t->h, 0x16, (uint16_t)(1000 + i), p40, 5, rep);
        if (n == 8 + RPG_LEN_REG && (rep[6] | rep[7] << 8) == 1000 + i) t->ok++; else t->bad++;
        if (libusb_control_transfer(t->m, 0xC0, 0x32, 0, 0, st, 10, 0) == 10) t->ok++; else t->bad++;
    }
    return NULL;
}

static _Atomic int loop_run;
static void *loop_main(void *arg)
{
    const struct client *c = arg; /* its callbacks run on this thread: no race on the counters */
    while (atomic_load(&loop_run) || c->callbacks < 64) pump(1, 5);
    return NULL;
}

TEST(threads)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    o.depth_urbs = 16;
    if (!mkcap(&o, "threads")) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, "0", 1), 0);
    libusb_device_handle *h = open_dev(0x02ae), *m = open_dev(0x02b0);
    if (!h || !m) { CHECK(0); libusb_exit(ctx); return; }
    struct client c;
    CHECK_EQ_INT(client_start(&c, h, 0x82, 16, 16, 1920), 0);
    c.wrap = 16 * RPG_PKTS;
    CHECK_EQ_INT(write_reg(h, 0x06, 2, 1), 10);
    atomic_store(&loop_run, 1);
    pthread_t lt, ct;
    struct cmd_thread t = { h, m, 0, 0 };
    pthread_create(&lt, NULL, loop_main, &c);
    pthread_create(&ct, NULL, cmd_main, &t);
    pthread_join(ct, NULL);
    atomic_store(&loop_run, 0);
    pthread_join(lt, NULL);
    CHECK_EQ_INT(t.ok, 600);
    CHECK_EQ_INT(t.bad, 0);
    CHECK(c.callbacks >= 64);
    client_stop(&c);
    libusb_close(m);
    libusb_close(h);
    libusb_exit(ctx);
}

/* After init (capture indexed, transfers allocated by the client) nothing is allocated: streaming,
 * resubmitting, commands, cancellation and looping at the end all run on fixed memory. */
/* Async control transfers: answered on the next handle_events, LIBUSB_TRANSFER_FREE_* honoured, and
 * a transfer may free itself in its callback. */
static int cb_status = -1, cb_len = -1, cb_tag = -1;
static void ctl_cb(struct libusb_transfer *t)
{
    cb_status = t->status;
    cb_len = t->actual_length;
    uint8_t *d = libusb_control_transfer_get_data(t);
    cb_tag = t->actual_length >= 8 ? d[6] | d[7] << 8 : -1;
}
static void ctl_cb_free(struct libusb_transfer *t) { ctl_cb(t); free(t->buffer); libusb_free_transfer(t); }

TEST(async_control)
{
    struct rpg_opts o;
    rpg_defaults(&o);
    if (!mkcap(&o, "async")) { CHECK(0); return; }
    CHECK_EQ_INT(start(cap, "0", 0), 0);
    libusb_device_handle *h = open_dev(0x02ae);
    if (!h) { CHECK(0); libusb_exit(ctx); return; }
    uint8_t *b = malloc(LIBUSB_CONTROL_SETUP_SIZE + 512);
    const uint8_t cmd[18] = { 'G', 'M', 5, 0, 0x16, 0, 0x21, 0x43, 0x40, 0, 0, 0, 0, 0, 0, 0, 0, 0 };
    libusb_fill_control_setup(b, 0x40, 0, 0, 0, 18);
    memcpy(b + LIBUSB_CONTROL_SETUP_SIZE, cmd, 18);
    struct libusb_transfer *t = libusb_alloc_transfer(0);
    libusb_fill_control_transfer(t, h, b, ctl_cb, NULL, 0);
    t->flags = LIBUSB_TRANSFER_FREE_BUFFER | LIBUSB_TRANSFER_FREE_TRANSFER;
    CHECK_EQ_INT(libusb_submit_transfer(t), 0);
    CHECK_EQ_INT(cb_status, -1); /* not before handle_events */
    pump(1, 10);
    CHECK_EQ_INT(cb_status, LIBUSB_TRANSFER_COMPLETED);
    CHECK_EQ_INT(cb_len, 18);
    b = malloc(LIBUSB_CONTROL_SETUP_SIZE + 512);
    libusb_fill_control_setup(b, 0xC0, 0, 0, 0, 512);
    t = libusb_alloc_transfer(0);
    libusb_fill_control_transfer(t, h, b, ctl_cb_free, NULL, 0);
    CHECK_EQ_INT(libusb_submit_transfer(t), 0);
    pump(1, 10);
    CHECK_EQ_INT(cb_status, LIBUSB_TRANSFER_COMPLETED);
    CHECK_EQ_INT(cb_len, 8 + RPG_LEN_REG);
    CHECK_EQ_INT(cb_tag, 0x4321);
    uint8_t small[LIBUSB_CONTROL_SETUP_SIZE + 4];
    libusb_fill_control_setup(small, 0xC0, 0, 0, 0, 512); /* buffer shorter than wLength */
    t = libusb_alloc_transfer(0);
    libusb_fill_control_transfer(t, h, small, ctl_cb, NULL, 0);
    t->length = sizeof small;
    CHECK_EQ_INT(libusb_submit_transfer(t), LIBUSB_ERROR_INVALID_PARAM);
    libusb_free_transfer(t);
    libusb_close(h);
    libusb_exit(ctx);
}

static char logbuf[4096];
static void log_sink(void *x, int level, const char *line, int len)
{
    (void)x; (void)level;
    size_t used = strlen(logbuf);
    if (used + (size_t)len + 1 < sizeof logbuf) { memcpy(logbuf + used, line, (size_t)len); logbuf[used + (size_t)len] = 0; }
}

TEST(errors_name_the_file)
{
    avb_log_set_sink(log_sink, NULL);
    logbuf[0] = 0;
    unsetenv("AVATARBOX_REPLAY");
    CHECK(libusb_init(&ctx) < 0);
    CHECK(strstr(logbuf, "AVATARBOX_REPLAY") != NULL);
    logbuf[0] = 0;
    char missing[320];
    snprintf(missing, sizeof missing, "%s/no-such.pcap", rp_dir);
    CHECK(start(missing, NULL, 0) < 0);
    CHECK(strstr(logbuf, missing) != NULL);
    logbuf[0] = 0;
    char junk[320];
    snprintf(junk, sizeof junk, "%s/junk.pcap", rp_dir);
    FILE *f = fopen(junk, "w");
    if (f) { fputs("this is not a pcap file at all, just text\n", f); fclose(f); }
    CHECK(start(junk, NULL, 0) < 0);
    CHECK(strstr(logbuf, junk) != NULL);
    logbuf[0] = 0;
    struct rpg_opts o;
    rpg_defaults(&o);
    CHECK(mkcap(&o, "speed") != NULL);
    CHECK(start(cap, "fast", 0) < 0);
    CHECK(strstr(logbuf, "AVATARBOX_REPLAY_SPEED") != NULL);
    avb_log_set_sink(NULL, NULL);
    NOTE("messages: %.200s", logbuf);
    /* a working init after failures */
    CHECK_EQ_INT(start(cap, "0", 0), 0);
    libusb_exit(ctx);
}

int main(void)
{
    rp_setup("replay-ctl");
    RUN(enumeration);
    RUN(inferred_devices);
    RUN(real_capture_noise);
    RUN(gm_matching_and_tags);
    RUN(async_control);
    RUN(threads);
    RUN(errors_name_the_file);
    int r = test_summary();
    rp_cleanup();
    return r;
}
