/* SPDX-License-Identifier: Apache-2.0 */
/* test_cap_synth.c — synthetic Kinect captures checked by an independent reader (cap_rx.h):
 * packet counts and sizes, header bytes, sequence numbers and wraps, timestamps, zero-length
 * packets, URB pairing and timing, enumeration descriptors per model, the camera command
 * exchanges with the real calibration, every fault type where the receiver would see it, the real
 * webnect frames reassembled byte for byte, and tshark/capinfos reading the result. */
#include <errno.h>

#include "../support/test.h"
#include "../support/webnect.h"
#include "cap_test_util.h"
#include "cap_rx.h"
#include "capture/cap_frames.h"
#include "capture/cap_synth.h"
#include "core/bytes.h"

/* ---------------------------------------------------------------- frame sources */
static uint8_t pattern_byte(int s, uint32_t index, size_t i)
{
    return (uint8_t)(i * 31u + (i >> 9) + index * 77u + (unsigned)s * 5u);
}
static int pattern_frames(void *ctx, enum cap_stream s, uint32_t index, uint8_t *dst, size_t len)
{
    int *calls = ctx;
    if (calls) calls[s]++;
    for (size_t i = 0; i < len; i++) dst[i] = pattern_byte(s, index, i);
    return 0;
}
static int failing_frames(void *ctx, enum cap_stream s, uint32_t index, uint8_t *dst, size_t len)
{
    (void)ctx;
    memset(dst, 0x55, len);
    return (s == CAP_STREAM_VIDEO && index == 1) ? -EIO : 0;
}

#define MAX_EVENTS 4096
static struct cap_fault_event events[MAX_EVENTS];
static unsigned n_events;
static void collect(void *ctx, const struct cap_fault_event *e)
{
    (void)ctx;
    if (n_events < MAX_EVENTS) events[n_events++] = *e;
}
static unsigned count_events(int kind)
{
    unsigned n = 0;
    for (unsigned i = 0; i < n_events; i++) n += events[i].kind == kind;
    return n;
}

static int synth(const char *path, const struct cap_synth_config *c, cap_frame_fn fn, void *ctx, struct cap_synth_report *rep)
{
    struct cap_writer *w;
    int rc = cap_pcap_create(path, 0, &w);
    if (rc) return rc;
    n_events = 0;
    rc = cap_synth_run(c, fn, ctx, w, collect, NULL, rep);
    int rc2 = cap_pcap_finish(w);
    return rc ? rc : rc2;
}

static void config(struct cap_synth_config *c, uint32_t frames)
{
    cap_synth_defaults(c);
    c->depth_frames = c->video_frames = frames;
}


/* ---------------------------------------------------------------- packetisation */
TEST(packet_counts_and_sizes)
{
    struct cap_synth_config c;
    config(&c, 3);
    struct cap_synth_report rep;
    int calls[2] = { 0, 0 };
    CHECK_EQ_INT(synth(t_path("p.pcap"), &c, pattern_frames, calls, &rep), 0);
    CHECK_EQ_INT(calls[0], 3);
    CHECK_EQ_INT(calls[1], 3);
    struct rx x;
    CHECK_EQ_INT(rx_load(t_path("p.pcap"), &x), 0);
    CHECK_EQ_INT(x.records, rep.records);
    for (int s = 0; s < 2; s++) {
        struct rx_stream *st = &x.s[s];
        uint32_t ppf = s ? 162 : 242, full = s ? 1920 : 1760, last = s ? 24 : 1144;
        CHECK_EQ_INT(st->np, 3 * ppf);
        unsigned bad_size = 0;
        for (size_t i = 0; i < st->np; i++)
            bad_size += st->p[i].len != ((i % ppf) == ppf - 1 ? last : full);
        CHECK_EQ_INT(bad_size, 0);
        CHECK_EQ_INT(st->slots, 16 * st->c_urbs);
        CHECK_EQ_INT(st->zero + st->np + st->err_slots, st->slots);
        CHECK(st->zero > 0);
        CHECK_EQ_INT(rep.s[s].zero_length, st->zero);
        CHECK_EQ_INT(rep.s[s].data_packets, 3 * ppf);
        CHECK_EQ_INT(rep.s[s].frames_done, 3);
        CHECK_EQ_INT(rep.s[s].frames_clean, 3);
        CHECK_EQ_INT(st->bad_desc, 0);
        CHECK_EQ_INT(st->err_slots, 16 * 16); /* only the 16 URBs cancelled at stop */
        CHECK_EQ_INT(st->enoent_urbs, 16);
        CHECK_EQ_INT(st->max_in_flight, 16);
        CHECK_EQ_INT(st->s_urbs, st->c_urbs);
        /* the packets of a frame sit in consecutive microframes; frames start 266-267 slots apart */
        unsigned gaps = 0;
        for (size_t i = 1; i < st->np; i++)
            if (i % ppf) gaps += st->p[i].slot != st->p[i - 1].slot + 1;
        CHECK_EQ_INT(gaps, 0);
        for (int f = 1; f < 3; f++) {
            uint32_t d = st->p[f * ppf].slot - st->p[(f - 1) * ppf].slot;
            CHECK(d == 266 || d == 267);
        }
    }
    CHECK_EQ_INT(x.unpaired_c, 0);
    CHECK_EQ_INT(x.pending_n, 0);
    CHECK_EQ_INT(x.time_backwards, 0);
    rx_free(&x);
}

TEST(header_bytes_sequence_numbers_and_wraps)
{
    struct cap_synth_config c;
    config(&c, 3);
    c.seq0[0] = 250;
    c.seq0[1] = 7;
    CHECK_EQ_INT(synth(t_path("h.pcap"), &c, pattern_frames, NULL, NULL), 0);
    struct rx x;
    CHECK_EQ_INT(rx_load(t_path("h.pcap"), &x), 0);
    for (int s = 0; s < 2; s++) {
        struct rx_stream *st = &x.s[s];
        uint32_t ppf = s ? 162 : 242;
        uint8_t hi = s ? 0x80 : 0x70;
        unsigned bad = 0, wraps = 0;
        for (size_t i = 0; i < st->np; i++) {
            const uint8_t *p = rx_pkt_bytes(st, i);
            uint32_t k = (uint32_t)(i % ppf);
            uint8_t want_flag = (uint8_t)(hi | (k == 0 ? 1 : k == ppf - 1 ? 5 : 2));
            bad += p[0] != 'R' || p[1] != 'B' || p[2] != 0 || p[3] != want_flag || p[4] != 0;
            bad += p[5] != (uint8_t)(c.seq0[s] + i);
            bad += avb_be16(p + 6) != st->p[i].len;
            if (i && p[5] == 0) wraps++;
            /* payload = the frame bytes in order */
            uint32_t payload = s ? 1908 : 1748;
            size_t base = (size_t)k * payload;
            for (uint32_t j = 0; j < st->p[i].len - 12; j += 97)
                bad += p[12 + j] != pattern_byte(s, (uint32_t)(i / ppf), base + j);
        }
        CHECK_EQ_INT(bad, 0);
        CHECK_EQ_INT(wraps, s ? 1 : 3); /* 726 depth packets from 250; 486 video from 7 */
        CHECK_EQ_INT(rx_pkt_bytes(st, 0)[5], c.seq0[s]);
    }
    rx_free(&x);
}

static uint32_t frame_ts(const struct rx_stream *st, uint32_t ppf, uint32_t f, int *same)
{
    uint32_t ts = avb_le32(rx_pkt_bytes(st, (size_t)f * ppf) + 8);
    for (uint32_t k = 1; k < ppf; k++)
        if (avb_le32(rx_pkt_bytes(st, (size_t)f * ppf + k) + 8) != ts) *same = 0;
    return ts;
}

static void check_timestamps(uint32_t tick0, int expect_wrap)
{
    struct cap_synth_config c;
    config(&c, 5);
    c.dev_tick0 = tick0;
    CHECK_EQ_INT(synth(t_path("t.pcap"), &c, pattern_frames, NULL, NULL), 0);
    struct rx x;
    CHECK_EQ_INT(rx_load(t_path("t.pcap"), &x), 0);
    int same = 1, wrapped = 0, d287 = 0, d288 = 0, bad = 0;
    for (uint32_t f = 1; f < 5; f++) {
        uint32_t a = frame_ts(&x.s[0], 242, f - 1, &same), b = frame_ts(&x.s[0], 242, f, &same);
        bad += b - a != 2002155u;
        wrapped += b < a;
        uint32_t va = frame_ts(&x.s[1], 162, f - 1, &same), vb = frame_ts(&x.s[1], 162, f, &same);
        d287 += vb - va == 2000287u;
        d288 += vb - va == 2000288u;
        wrapped += vb < va;
    }
    CHECK(same);
    CHECK_EQ_INT(bad, 0);
    CHECK_EQ_INT(d287 + d288, 4);
    CHECK(d287 >= 1 && d288 >= 1);
    CHECK_EQ_INT(wrapped > 0, expect_wrap);
    /* a frame's timestamp is the device tick of its first microframe: 7500 ticks per slot */
    uint32_t ts0 = frame_ts(&x.s[0], 242, 0, &same), ts1 = frame_ts(&x.s[1], 162, 0, &same);
    int64_t dslots = (int64_t)x.s[1].p[0].slot - (int64_t)x.s[0].p[0].slot;
    (void)dslots;
    CHECK_EQ_INT((ts0 - tick0) % 7500u, 0);
    CHECK_EQ_INT((ts1 - tick0) % 7500u, 0);
    rx_free(&x);
}
TEST(timestamps_60mhz_frame_deltas) { check_timestamps(0x10000000u, 0); }
TEST(timestamps_wrap_at_2_32) { check_timestamps(0xFFF00000u, 1); }

TEST(urbs_every_2ms_paired_and_in_time_order)
{
    struct cap_synth_config c;
    config(&c, 2);
    struct cap_synth_report rep;
    CHECK_EQ_INT(synth(t_path("u.pcap"), &c, pattern_frames, NULL, &rep), 0);
    struct rx x;
    CHECK_EQ_INT(rx_load(t_path("u.pcap"), &x), 0);
    for (int s = 0; s < 2; s++) {
        CHECK_EQ_INT(x.s[s].bad_c_spacing, 0);
        CHECK_EQ_INT(x.s[s].bad_start_frame, 0);
        CHECK_EQ_INT(x.s[s].c_urbs, rep.s[s].urbs);
        CHECK(x.s[s].ok_urbs > 30);
    }
    CHECK_EQ_INT(x.time_backwards, 0);
    CHECK_EQ_INT(x.unpaired_c, 0);
    CHECK_EQ_INT(rep.records, x.records);
    rx_free(&x);
}

/* ---------------------------------------------------------------- enumeration and commands */
static const struct rx_ctl *find_desc(const struct rx *x, uint8_t dev, uint16_t wvalue)
{
    for (size_t i = 0; i < x->nctl; i++)
        if (x->ctl[i].devnum == dev && x->ctl[i].setup[0] == 0x80 && x->ctl[i].setup[1] == 6 &&
            avb_le16(x->ctl[i].setup + 2) == wvalue && (wvalue != 0x0200 || avb_le16(x->ctl[i].setup + 6) > 9))
            return &x->ctl[i];
    return NULL;
}
static void string_of(const struct rx_ctl *c, char *out, size_t n)
{
    size_t k = 0;
    for (uint32_t i = 2; c && i + 1 < c->len && k + 1 < n; i += 2) out[k++] = (char)c->data[i];
    out[k] = 0;
}

static void check_device(const struct rx *x, uint8_t dev, uint16_t pid, int bcd_1414, const char *serial, int n_if)
{
    const struct rx_ctl *d = find_desc(x, dev, 0x0100);
    CHECK(d != NULL);
    if (!d) return;
    CHECK_EQ_INT(d->len, 18);
    CHECK_EQ_INT(avb_le16(d->data + 8), 0x045e);
    CHECK_EQ_INT(avb_le16(d->data + 10), pid);
    if (bcd_1414 >= 0) CHECK_EQ_INT(avb_le16(d->data + 12) == 0x010B, bcd_1414);
    CHECK_EQ_INT(d->data[16] != 0, serial != NULL);
    if (serial) {
        char s[80];
        string_of(find_desc(x, dev, (uint16_t)(0x0300 | d->data[16])), s, sizeof s);
        CHECK(!strcmp(s, serial));
        if (strcmp(s, serial)) NOTE("device %u serial '%s', expected '%s'", dev, s, serial);
    }
    const struct rx_ctl *cfg = find_desc(x, dev, 0x0200);
    CHECK(cfg && cfg->len == avb_le16(cfg->data + 2));
    if (cfg) CHECK_EQ_INT(cfg->data[4], n_if);
}

/* Endpoint descriptors of address ep in a configuration: count and the alt setting they are in. */
static int iso_endpoint(const struct rx_ctl *cfg, uint8_t ep, int *alt)
{
    int found = 0, cur_alt = 0;
    for (uint32_t i = 0; cfg && i + 1 < cfg->len; i += cfg->data[i]) {
        if (!cfg->data[i]) break;
        if (cfg->data[i + 1] == 4) cur_alt = cfg->data[i + 3];
        if (cfg->data[i + 1] == 5 && cfg->data[i + 2] == ep && cfg->data[i + 3] == 1 && avb_le16(cfg->data + i + 4) == 0x0BC0) {
            found++;
            *alt = cur_alt;
        }
    }
    return found;
}

TEST(enumeration_model_1414)
{
    struct cap_synth_config c;
    config(&c, 1);
    c.serial = "B00367707445012B";
    CHECK_EQ_INT(synth(t_path("e.pcap"), &c, pattern_frames, NULL, NULL), 0);
    struct rx x;
    CHECK_EQ_INT(rx_load(t_path("e.pcap"), &x), 0);
    check_device(&x, 3, 0x02b0, -1, NULL, 1);
    check_device(&x, 4, 0x02ad, -1, NULL, 2);
    check_device(&x, 5, 0x02ae, 1, "B00367707445012B", 1);
    int alt = -1;
    CHECK_EQ_INT(iso_endpoint(find_desc(&x, 5, 0x0200), 0x81, &alt), 1);
    CHECK_EQ_INT(iso_endpoint(find_desc(&x, 5, 0x0200), 0x82, &alt), 1);
    CHECK_EQ_INT(alt, 0);
    /* enumeration comes first: every descriptor request precedes the first GM command */
    size_t first_gm = 0;
    while (first_gm < x.nctl && x.ctl[first_gm].setup[0] != 0x40) first_gm++;
    CHECK_EQ_INT(first_gm, 6 + 6 + 7); /* 7 requests per device, 6 without a serial (motor, audio) */
    rx_free(&x);
}

TEST(enumeration_models_1473_k4w_and_two_kinects)
{
    struct cap_synth_config c;
    config(&c, 1);
    c.model = CAP_MODEL_1473;
    c.serial = "A44887C10800045A";
    CHECK_EQ_INT(synth(t_path("e2.pcap"), &c, pattern_frames, NULL, NULL), 0);
    struct rx x;
    CHECK_EQ_INT(rx_load(t_path("e2.pcap"), &x), 0);
    CHECK(find_desc(&x, 3, 0x0100) == NULL);  /* no motor device */
    check_device(&x, 4, 0x02ad, 0, "A44887C10800045A", 2);
    check_device(&x, 5, 0x02ae, 0, "0000000000000000", 1);
    rx_free(&x);

    c.model = CAP_MODEL_K4W;
    CHECK_EQ_INT(synth(t_path("e3.pcap"), &c, pattern_frames, NULL, NULL), 0);
    CHECK_EQ_INT(rx_load(t_path("e3.pcap"), &x), 0);
    check_device(&x, 4, 0x02c3, 0, "A44887C10800045A", 2);
    check_device(&x, 5, 0x02bf, 0, "0000000000000000", 1);
    int alt = -1;
    CHECK_EQ_INT(iso_endpoint(find_desc(&x, 5, 0x0200), 0x82, &alt), 1);
    CHECK_EQ_INT(alt, 1);
    rx_free(&x);

    config(&c, 1);
    c.n_kinects = 2;
    c.serial = "A00366A08792039A";
    CHECK_EQ_INT(synth(t_path("e4.pcap"), &c, pattern_frames, NULL, NULL), 0);
    CHECK_EQ_INT(rx_load(t_path("e4.pcap"), &x), 0);
    check_device(&x, 5, 0x02ae, 1, "A00366A08792039A", 1);
    check_device(&x, 6, 0x02b0, -1, NULL, 1);
    check_device(&x, 8, 0x02ae, 1, "A00366A087920391", 1);
    rx_free(&x);
}

struct gm { uint16_t cmd, tag; const uint8_t *req; uint32_t req_len; const uint8_t *rep; uint32_t rep_len; uint64_t rec; };

/* Pairs each GM OUT with the RB IN after it; returns the count, checks the reply rules. */
static size_t gm_list(const struct rx *x, struct gm *out, size_t max)
{
    size_t n = 0;
    for (size_t i = 0; i + 1 < x->nctl && n < max; i++) {
        const struct rx_ctl *o = &x->ctl[i], *in = &x->ctl[i + 1];
        if (o->setup[0] != 0x40 || o->devnum != 5) continue;
        CHECK(o->len >= 8 && o->data[0] == 'G' && o->data[1] == 'M');
        CHECK_EQ_INT(avb_le16(o->data + 2) * 2, o->len - 8);
        CHECK_EQ_INT(in->setup[0], 0xC0);
        CHECK_EQ_INT(avb_le16(in->setup + 6), 512);
        CHECK(in->len >= 8 && in->data[0] == 'R' && in->data[1] == 'B');
        CHECK_EQ_INT(avb_le16(in->data + 4), avb_le16(o->data + 4));
        CHECK_EQ_INT(avb_le16(in->data + 6), avb_le16(o->data + 6));
        CHECK_EQ_INT(avb_le16(in->data + 2) * 2, in->len - 8);
        out[n++] = (struct gm){ (uint16_t)avb_le16(o->data + 4), (uint16_t)avb_le16(o->data + 6), o->data + 8, o->len - 8,
                                in->data + 8, in->len - 8, o->rec_s };
    }
    return n;
}

static void check_commands(enum cap_model model)
{
    struct cap_synth_config c;
    config(&c, 1);
    c.model = model;
    CHECK_EQ_INT(synth(t_path("c.pcap"), &c, pattern_frames, NULL, NULL), 0);
    struct rx x;
    CHECK_EQ_INT(rx_load(t_path("c.pcap"), &x), 0);
    struct gm g[64];
    size_t n = gm_list(&x, g, 64);
    CHECK_EQ_INT(n, 4 + 7 + 5 + 2);
    if (n < 18) { rx_free(&x); return; }
    for (size_t i = 0; i < n; i++) CHECK_EQ_INT(g[i].tag, i);
    /* open sequence */
    CHECK(g[0].cmd == 0x16 && avb_le16(g[0].req) == 0x41 && g[0].rep_len == 8);
    CHECK(g[1].cmd == 0x04 && g[1].req_len == 10);
    CHECK_EQ_INT(g[1].rep_len, model == CAP_MODEL_1414 ? 322 : 334);
    CHECK(g[2].cmd == 0x16 && avb_le16(g[2].req) == 0x40 && g[2].rep_len == 118);
    CHECK(g[3].cmd == 0x16 && avb_le16(g[3].req) == 0x00 && g[3].rep_len == 4);
    const struct cap_kinect_calib *k = &cap_kinect_1414_calib;
    float zp[4];
    memcpy(zp, g[1].rep + 94, sizeof zp);
    CHECK_NEAR(zp[0], 7.5, 1e-6);
    CHECK_NEAR(zp[1], 2.3, 1e-6);
    CHECK_NEAR(zp[2], 120.0, 1e-6);
    CHECK_NEAR(zp[3], 0.1042, 1e-7);
    int bad = 0;
    for (int i = 0; i < 29; i++) bad += (int32_t)avb_le32(g[2].rep + 2 + 4 * i) != k->reg[i];
    CHECK_EQ_INT(bad, 0);
    CHECK_EQ_INT(avb_le32(g[2].rep + 2 + 4 * 5), 6161); /* dx_start of the recorded device */
    CHECK_EQ_INT(avb_le16(g[3].rep + 2), 200);          /* const shift */
    /* stream starts and stops: register writes with 2-byte zero replies */
    static const uint16_t want[14][2] = { { 0x105, 0 }, { 0x06, 0 }, { 0x12, 3 }, { 0x13, 1 }, { 0x14, 0x1E },
        { 0x06, 2 }, { 0x17, 0 }, { 0x0C, 0 }, { 0x0D, 1 }, { 0x0E, 0x1E }, { 0x05, 1 }, { 0x47, 0 }, { 0x06, 0 }, { 0x05, 0 } };
    for (int i = 0; i < 14; i++) {
        const struct gm *w = &g[4 + i];
        CHECK(w->cmd == 0x03 && w->req_len == 4 && w->rep_len == 2 && avb_le16(w->rep) == 0);
        CHECK_EQ_INT(avb_le16(w->req), want[i][0]);
        CHECK_EQ_INT(avb_le16(w->req + 2), want[i][1]);
    }
    /* the 16 depth submits precede the first depth register write; data only after 0x06<-2 */
    struct cap_reader *r;
    CHECK_EQ_INT(cap_pcap_open(t_path("c.pcap"), &r), 0);
    struct usb_event e;
    int depth_s_before = 0, video_s_before = 0;
    uint64_t first_depth_data = 0;
    while (cap_pcap_next(r, &e) == 1) {
        uint64_t rec = cap_pcap_record_index(r);
        if (e.type == 'S' && e.endpoint == 0x82 && rec < g[4].rec) depth_s_before++;
        if (e.type == 'S' && e.endpoint == 0x81 && rec < g[11].rec) video_s_before++;
        if (!first_depth_data && e.type == 'C' && e.endpoint == 0x82 && e.length > 0) first_depth_data = rec;
    }
    cap_pcap_close(r);
    CHECK_EQ_INT(depth_s_before, 16);
    CHECK_EQ_INT(video_s_before, 16);
    CHECK(first_depth_data > g[9].rec); /* after the 0x06<-2 exchange */
    rx_free(&x);
}
TEST(camera_commands_1414) { check_commands(CAP_MODEL_1414); }
TEST(camera_commands_1473) { check_commands(CAP_MODEL_1473); }

/* ---------------------------------------------------------------- real frames */
static uint8_t *web_depth, *web_bayer;
static int webnect_frames(void *ctx, enum cap_stream s, uint32_t index, uint8_t *dst, size_t len)
{
    (void)ctx; (void)index;
    memcpy(dst, s == CAP_STREAM_DEPTH ? web_depth : web_bayer, len);
    return 0;
}
struct cmp { const uint8_t *want; int equal, frames; uint32_t ts[4]; };
static void compare_frame(void *ctx, uint32_t ts, const uint8_t *frame, size_t len)
{
    struct cmp *c = ctx;
    if (c->frames < 4) c->ts[c->frames] = ts;
    c->frames++;
    c->equal += memcmp(frame, c->want, len) == 0;
}

TEST(webnect_frames_packetised_and_reassembled_exactly)
{
    const char *d = test_shared_data();
    if (!d) SKIP("../shared/data absent");
    web_depth = test_webnect_read(d, "depth.11bit.raw", CAP_DEPTH_FRAME_BYTES);
    web_bayer = test_webnect_read(d, "bayer.raw", CAP_BAYER_FRAME_BYTES);
    if (!web_depth || !web_bayer) SKIP("webnect frames missing or of the wrong size");
    /* the real depth frame decodes to 812..1018 with 20258 pixels of 2047 (SOURCE.txt says 812..1046;
     * an independent big-integer decode in Python gives 1018 too) */
    static uint16_t px[640 * 480];
    cap_depth_unpack11(web_depth, px);
    struct test_depth_span sp = test_depth11_span(px, 640 * 480);
    CHECK_EQ_INT(sp.none, 20258);
    CHECK_EQ_INT(sp.lo, 812);
    CHECK_EQ_INT(sp.hi, 1018);
    struct cap_synth_config c;
    config(&c, 3);
    CHECK_EQ_INT(synth(t_path("w.pcap"), &c, webnect_frames, NULL, NULL), 0);
    struct rx x;
    CHECK_EQ_INT(rx_load(t_path("w.pcap"), &x), 0);
    static uint8_t buf[CAP_DEPTH_FRAME_BYTES];
    struct cmp cd = { web_depth, 0, 0, { 0 } }, cv = { web_bayer, 0, 0, { 0 } };
    CHECK_EQ_INT(rx_reassemble(&x.s[0], 1, buf, compare_frame, &cd), 3);
    CHECK_EQ_INT(cd.equal, 3);
    CHECK_EQ_INT(rx_reassemble(&x.s[1], 0, buf, compare_frame, &cv), 3);
    CHECK_EQ_INT(cv.equal, 3);
    CHECK_EQ_INT(cd.ts[2] - cd.ts[1], 2002155u);
    rx_free(&x);
    free(web_depth);
    free(web_bayer);
}

/* ---------------------------------------------------------------- faults */
/* Sequence gaps per stream: sum of (seq - expected) mod 256 over data packets. */
static unsigned seq_gap_sum(const struct rx_stream *st, unsigned *n_gaps, unsigned gap_of)
{
    unsigned sum = 0, n = 0;
    for (size_t i = 1; i < st->np; i++) {
        unsigned g = (uint8_t)(rx_pkt_bytes(st, i)[5] - rx_pkt_bytes(st, i - 1)[5] - 1);
        sum += g;
        if (g && (!gap_of || g == gap_of)) n++;
    }
    if (n_gaps) *n_gaps = n;
    return sum;
}

TEST(fault_random_loss_is_counted_and_visible)
{
    struct cap_synth_config c;
    config(&c, 4);
    c.loss_rate = 0.02;
    c.seed = 5;
    struct cap_synth_report rep;
    CHECK_EQ_INT(synth(t_path("l.pcap"), &c, pattern_frames, NULL, &rep), 0);
    struct rx x;
    CHECK_EQ_INT(rx_load(t_path("l.pcap"), &x), 0);
    unsigned lost = (unsigned)(rep.s[0].lost + rep.s[1].lost);
    CHECK(lost > 10 && lost < 80); /* ~2 % of 1616 */
    CHECK_EQ_INT(count_events(CAP_FAULT_LOSS), lost);
    for (int s = 0; s < 2; s++) {
        CHECK_EQ_INT(x.s[s].proto_slots, rep.s[s].lost);
        /* gaps between delivered packets, plus losses after the last delivered one */
        uint8_t last_rx = rx_pkt_bytes(&x.s[s], x.s[s].np - 1)[5];
        CHECK_EQ_INT(seq_gap_sum(&x.s[s], NULL, 0) + (uint8_t)(rep.s[s].last_seq - last_rx), rep.s[s].lost);
        CHECK_EQ_INT(x.s[s].np + rep.s[s].lost, rep.s[s].data_packets);
        CHECK(rep.s[s].frames_clean < 4);
    }
    /* every event names the C record that shows the lost slot */
    struct cap_reader *r;
    CHECK_EQ_INT(cap_pcap_open(t_path("l.pcap"), &r), 0);
    struct usb_event e;
    unsigned k = 0, seen = 0;
    while (cap_pcap_next(r, &e) == 1 && k < n_events) {
        uint64_t rec = cap_pcap_record_index(r);
        while (k < n_events && events[k].record == rec) {
            int has = 0;
            for (uint32_t i = 0; i < e.n_iso; i++) has |= e.iso[i].status == -71;
            seen += has && e.type == 'C' && e.endpoint == events[k].endpoint && e.urb_id == events[k].urb_id;
            k++;
        }
    }
    cap_pcap_close(r);
    CHECK_EQ_INT(seen, n_events);
    /* the receiver reassembles exactly the frames the report calls clean */
    static uint8_t buf[CAP_DEPTH_FRAME_BYTES];
    CHECK_EQ_INT(rx_reassemble(&x.s[0], 1, buf, NULL, NULL), rep.s[0].frames_clean);
    CHECK_EQ_INT(rx_reassemble(&x.s[1], 0, buf, NULL, NULL), rep.s[1].frames_clean);
    rx_free(&x);
}

TEST(same_seed_same_bytes_other_seed_other_bytes)
{
    struct cap_synth_config c;
    config(&c, 2);
    c.loss_rate = 0.05;
    c.seed = 42;
    CHECK_EQ_INT(synth(t_path("d1.pcap"), &c, pattern_frames, NULL, NULL), 0);
    CHECK_EQ_INT(synth(t_path("d2.pcap"), &c, pattern_frames, NULL, NULL), 0);
    c.seed = 43;
    CHECK_EQ_INT(synth(t_path("d3.pcap"), &c, pattern_frames, NULL, NULL), 0);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "cmp -s '%s' '%s'", t_path("d1.pcap"), t_path("d2.pcap"));
    CHECK_EQ_INT(system(cmd), 0);
    snprintf(cmd, sizeof cmd, "cmp -s '%s' '%s'", t_path("d1.pcap"), t_path("d3.pcap"));
    CHECK(system(cmd) != 0);
}

TEST(fault_burst_gap_at_the_named_frame)
{
    struct cap_synth_config c;
    config(&c, 3);
    c.faults[c.n_faults++] = (struct cap_fault_spec){ CAP_FAULT_BURST, CAP_STREAM_DEPTH, 1, 100, 10 };
    struct cap_synth_report rep;
    CHECK_EQ_INT(synth(t_path("b.pcap"), &c, pattern_frames, NULL, &rep), 0);
    struct rx x;
    CHECK_EQ_INT(rx_load(t_path("b.pcap"), &x), 0);
    unsigned gaps;
    CHECK_EQ_INT(seq_gap_sum(&x.s[0], &gaps, 0), 10);
    CHECK_EQ_INT(gaps, 1);
    CHECK_EQ_INT(count_events(CAP_FAULT_BURST), 10);
    CHECK_EQ_INT(events[0].frame, 1);
    CHECK_EQ_INT(events[0].packet, 100);
    /* the packet after the gap is frame 1's packet 110: its payload proves the position */
    size_t i = 242 + 100;
    const uint8_t *p = rx_pkt_bytes(&x.s[0], i);
    CHECK_EQ_INT(p[12], pattern_byte(0, 1, 110 * 1748));
    CHECK_EQ_INT(rep.s[0].frames_clean, 2);
    CHECK_EQ_INT(rep.s[1].frames_clean, 3);
    rx_free(&x);
}

TEST(fault_bad_magic_flag_truncate_seq_jump)
{
    struct cap_synth_config c;
    config(&c, 3);
    c.seed = 9;
    static const uint8_t kinds[4] = { CAP_FAULT_BAD_MAGIC, CAP_FAULT_BAD_FLAG, CAP_FAULT_TRUNCATE, CAP_FAULT_SEQ_JUMP };
    for (int k = 0; k < 4; k++)
        for (int i = 0; i < 2; i++)
            c.faults[c.n_faults++] = (struct cap_fault_spec){ kinds[k], (uint8_t)i, CAP_SYNTH_RANDOM, 0, 0 };
    struct cap_synth_report rep;
    CHECK_EQ_INT(synth(t_path("f.pcap"), &c, pattern_frames, NULL, &rep), 0);
    struct rx x;
    CHECK_EQ_INT(rx_load(t_path("f.pcap"), &x), 0);
    unsigned magic = 0, flag = 0, trunc = 0, jumps = 0;
    for (int s = 0; s < 2; s++) {
        struct rx_stream *st = &x.s[s];
        for (size_t i = 0; i < st->np; i++) {
            const uint8_t *p = rx_pkt_bytes(st, i);
            magic += p[0] == 'R' && p[1] == 'X';
            flag += (p[3] & 0x0F) == 3;
            if (st->p[i].len < avb_be16(p + 6)) {
                trunc++;
                CHECK_EQ_INT(st->p[i].len, (avb_be16(p + 6) / 2) & ~1u);
            }
        }
        unsigned g;
        seq_gap_sum(st, &g, 3);
        jumps += g;
        CHECK_EQ_INT(st->proto_slots, 0);
    }
    CHECK_EQ_INT(magic, 2);
    CHECK_EQ_INT(flag, 2);
    CHECK_EQ_INT(trunc, 2);
    CHECK_EQ_INT(jumps, 2);
    CHECK_EQ_INT(rep.s[0].bad_magic + rep.s[1].bad_magic, 2);
    CHECK_EQ_INT(rep.s[0].seq_jumps + rep.s[1].seq_jumps, 2);
    CHECK_EQ_INT(count_events(CAP_FAULT_BAD_MAGIC), 2);
    CHECK_EQ_INT(count_events(CAP_FAULT_BAD_FLAG), 2);
    CHECK_EQ_INT(count_events(CAP_FAULT_TRUNCATE), 2);
    CHECK_EQ_INT(count_events(CAP_FAULT_SEQ_JUMP), 2);
    for (unsigned i = 0; i < n_events; i++) CHECK(events[i].packet >= 1 && events[i].packet <= 240);
    rx_free(&x);
}

TEST(fault_explicit_jump_and_truncate_sizes)
{
    struct cap_synth_config c;
    config(&c, 2);
    c.faults[c.n_faults++] = (struct cap_fault_spec){ CAP_FAULT_SEQ_JUMP, CAP_STREAM_DEPTH, 0, 50, 7 };
    c.faults[c.n_faults++] = (struct cap_fault_spec){ CAP_FAULT_TRUNCATE, CAP_STREAM_VIDEO, 1, 20, 100 };
    struct cap_synth_report rep;
    CHECK_EQ_INT(synth(t_path("j.pcap"), &c, pattern_frames, NULL, &rep), 0);
    struct rx x;
    CHECK_EQ_INT(rx_load(t_path("j.pcap"), &x), 0);
    unsigned g;
    CHECK_EQ_INT(seq_gap_sum(&x.s[0], &g, 0), 7);
    CHECK_EQ_INT(g, 1);
    CHECK_EQ_INT((uint8_t)(rx_pkt_bytes(&x.s[0], 50)[5] - rx_pkt_bytes(&x.s[0], 49)[5]), 8);
    CHECK_EQ_INT(x.s[1].p[162 + 20].len, 100);
    CHECK_EQ_INT(avb_be16(rx_pkt_bytes(&x.s[1], 162 + 20) + 6), 1920);
    CHECK_EQ_INT(count_events(CAP_FAULT_SEQ_JUMP), 1);
    CHECK_EQ_INT(events[0].detail, 7);
    CHECK_EQ_INT(rep.s[0].frames_clean, 1);
    CHECK_EQ_INT(rep.s[1].frames_clean, 1);
    static uint8_t buf[CAP_DEPTH_FRAME_BYTES];
    CHECK_EQ_INT(rx_reassemble(&x.s[0], 1, buf, NULL, NULL), 1);
    CHECK_EQ_INT(rx_reassemble(&x.s[1], 0, buf, NULL, NULL), 1);
    rx_free(&x);
}

TEST(fault_stall_epipe_then_gap_then_recovery)
{
    struct cap_synth_config c;
    config(&c, 4);
    c.faults[c.n_faults++] = (struct cap_fault_spec){ CAP_FAULT_STALL, CAP_STREAM_DEPTH, 1, 0, 5 };
    struct cap_synth_report rep;
    CHECK_EQ_INT(synth(t_path("s.pcap"), &c, pattern_frames, NULL, &rep), 0);
    struct rx x;
    CHECK_EQ_INT(rx_load(t_path("s.pcap"), &x), 0);
    CHECK_EQ_INT(x.s[0].epipe_urbs, 5);
    CHECK_EQ_INT(x.s[1].epipe_urbs, 0);
    CHECK_EQ_INT(rep.s[0].stalled_urbs, 5);
    CHECK_EQ_INT(count_events(CAP_FAULT_STALL), 5);
    unsigned lost = 0;
    for (unsigned i = 0; i < n_events; i++) lost += (unsigned)events[i].detail;
    CHECK_EQ_INT(lost, rep.s[0].lost);
    CHECK(lost > 0);
    CHECK_EQ_INT(seq_gap_sum(&x.s[0], NULL, 0), lost);
    CHECK_EQ_INT(x.s[0].err_slots, 5 * 16 + 16 * 16); /* stalled, then the 16 cancelled at stop */
    static uint8_t buf[CAP_DEPTH_FRAME_BYTES];
    CHECK_EQ_INT(rx_reassemble(&x.s[0], 1, buf, NULL, NULL), rep.s[0].frames_clean);
    CHECK(rep.s[0].frames_clean >= 2); /* recovered after the stall */
    rx_free(&x);
}

static void check_unplug(int status)
{
    struct cap_synth_config c;
    config(&c, 3);
    c.unplug_status = status;
    c.faults[c.n_faults++] = (struct cap_fault_spec){ CAP_FAULT_UNPLUG, CAP_STREAM_DEPTH, 1, 0, 0 };
    struct cap_synth_report rep;
    CHECK_EQ_INT(synth(t_path("x.pcap"), &c, pattern_frames, NULL, &rep), 0);
    struct rx x;
    CHECK_EQ_INT(rx_load(t_path("x.pcap"), &x), 0);
    CHECK(rep.unplugged);
    CHECK_EQ_INT(x.first_gone_rec, rep.unplug_record);
    CHECK_EQ_INT(x.gone_status, status);
    CHECK_EQ_INT(x.s_after_gone, 0);
    CHECK_EQ_INT(x.ok_after_gone, 0);
    CHECK_EQ_INT(x.s[0].gone_urbs + x.s[1].gone_urbs, 32); /* every URB in flight on both endpoints */
    CHECK_EQ_INT(x.s[0].enoent_urbs + x.s[1].enoent_urbs, 0); /* no stop sequence */
    CHECK_EQ_INT(x.pending_n, 0);
    CHECK_EQ_INT(x.records, rep.records);
    CHECK_EQ_INT(rep.s[0].frames_done, 1);
    CHECK_EQ_INT(count_events(CAP_FAULT_UNPLUG), 1);
    /* depth frame 1 stops at packet 121 */
    CHECK_EQ_INT(x.s[0].np, 242 + 121);
    rx_free(&x);
}
TEST(fault_unplug_eshutdown_then_nothing) { check_unplug(-ESHUTDOWN); }
TEST(fault_unplug_enodev) { check_unplug(-ENODEV); }

/* ---------------------------------------------------------------- tools and errors */
TEST(tshark_and_capinfos_read_synthesised_capture)
{
    if (!t_have("tshark") || !t_have("capinfos")) SKIP("tshark/capinfos not installed");
    struct cap_synth_config c;
    config(&c, 1);
    struct cap_synth_report rep;
    const char *p = t_path("ts.pcap");
    CHECK_EQ_INT(synth(p, &c, pattern_frames, NULL, &rep), 0);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "capinfos -c -M '%s' 2>/dev/null | sed -n 's/^Number of packets: *//p'", p);
    char *out = t_shell(cmd, NULL);
    CHECK(out && strtoull(out, NULL, 10) == rep.records);
    snprintf(cmd, sizeof cmd, "tshark -r '%s' -Y \"usb.urb_type == 'C' && usb.transfer_type == 0 && usb.iso.iso_len == 1144\" "
             "-T fields -e usb.endpoint_address -e usb.iso.iso_len 2>/dev/null | head -1", p);
    out = t_shell(cmd, NULL);
    CHECK(out && !strncmp(out, "0x82\t", 5) && strstr(out, "1760,1144"));
    snprintf(cmd, sizeof cmd, "tshark -r '%s' -Y 'usb.setup.bRequest == 6' -T fields -e usb.device_address 2>/dev/null | sort -u | tr '\\n' ' '", p);
    out = t_shell(cmd, NULL);
    CHECK(out && !strcmp(out, "3 4 5 "));
    snprintf(cmd, sizeof cmd, "tshark -r '%s' -Y 'usb.idProduct == 0x02ae' -T fields -e usb.bcdDevice 2>/dev/null", p);
    out = t_shell(cmd, NULL);
    CHECK(out && !strcmp(out, "0x010b\n"));
    if (out && strcmp(out, "0x010b\n")) NOTE("tshark bcdDevice: %s", out);
}

TEST(bad_config_and_failing_source_are_errors)
{
    struct cap_synth_config c;
    config(&c, 2);
    c.n_kinects = 0;
    t_log[0] = 0;
    CHECK_EQ_INT(synth(t_path("bad.pcap"), &c, pattern_frames, NULL, NULL), -EINVAL);
    CHECK(strstr(t_log, "n_kinects") != NULL);
    config(&c, 2);
    c.loss_rate = 1.5;
    CHECK_EQ_INT(synth(t_path("bad.pcap"), &c, pattern_frames, NULL, NULL), -EINVAL);
    CHECK(strstr(t_log, "loss_rate") != NULL);
    config(&c, 3);
    CHECK_EQ_INT(synth(t_path("bad.pcap"), &c, failing_frames, NULL, NULL), -EIO);
    CHECK(strstr(t_log, "video frame 1") != NULL);
}

TEST(one_stream_only)
{
    struct cap_synth_config c;
    config(&c, 2);
    c.video_frames = 0;
    struct cap_synth_report rep;
    CHECK_EQ_INT(synth(t_path("o.pcap"), &c, pattern_frames, NULL, &rep), 0);
    struct rx x;
    CHECK_EQ_INT(rx_load(t_path("o.pcap"), &x), 0);
    CHECK_EQ_INT(x.s[1].c_urbs + x.s[1].s_urbs, 0);
    CHECK_EQ_INT(x.s[0].np, 2 * 242);
    struct gm g[32];
    CHECK_EQ_INT(gm_list(&x, g, 32), 4 + 7 + 1);
    rx_free(&x);
}

int main(void)
{
    t_setup();
    RUN(packet_counts_and_sizes);
    RUN(header_bytes_sequence_numbers_and_wraps);
    RUN(timestamps_60mhz_frame_deltas);
    RUN(timestamps_wrap_at_2_32);
    RUN(urbs_every_2ms_paired_and_in_time_order);
    RUN(enumeration_model_1414);
    RUN(enumeration_models_1473_k4w_and_two_kinects);
    RUN(camera_commands_1414);
    RUN(camera_commands_1473);
    RUN(webnect_frames_packetised_and_reassembled_exactly);
    RUN(fault_random_loss_is_counted_and_visible);
    RUN(same_seed_same_bytes_other_seed_other_bytes);
    RUN(fault_burst_gap_at_the_named_frame);
    RUN(fault_bad_magic_flag_truncate_seq_jump);
    RUN(fault_explicit_jump_and_truncate_sizes);
    RUN(fault_stall_epipe_then_gap_then_recovery);
    RUN(fault_unplug_eshutdown_then_nothing);
    RUN(fault_unplug_enodev);
    RUN(tshark_and_capinfos_read_synthesised_capture);
    RUN(bad_config_and_failing_source_are_errors);
    RUN(one_stream_only);
    t_teardown();
    return test_summary();
}
