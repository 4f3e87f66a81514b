/* SPDX-License-Identifier: Apache-2.0 */
/* test_kin_dev.c — streams end to end over the fake backend: start order, frames through the
 * pool, stop/cancel, device gone, and no allocation on the packet/frame path (malloc wrapped). */
#include <errno.h>
#include <sys/eventfd.h>
#include <unistd.h>
#include <stdlib.h>

#include "../support/test.h"
#include "core/log.h"
#include "kin_fixture.h"
#include "kin_synth.h"
#include "kinect/kin_priv.h"
#include "kinect/kin_decode.h"
#include "kinect/kin_unpack.h"

/* -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc (tests/kinect/module.mk) */
void *__real_malloc(size_t n);
void *__real_calloc(size_t a, size_t b);
void *__real_realloc(void *p, size_t n);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t a, size_t b);
void *__wrap_realloc(void *p, size_t n);
static int n_allocs;
void *__wrap_malloc(size_t n) { n_allocs++; return __real_malloc(n); }
void *__wrap_calloc(size_t a, size_t b) { n_allocs++; return __real_calloc(a, b); }
void *__wrap_realloc(void *p, size_t n) { n_allocs++; return __real_realloc(p, n); }

static struct kin_dev *dev;
static uint8_t pkt[2048];

static int open_streams(enum kin_mode_id d, enum kin_mode_id v)
{
    fx_1414();
    struct kin_settings s = fx_settings();
    dev = NULL;
    int r = kin_open(NULL, NULL, 0, &s, d, v, &fx_arena, &dev);
    return r;
}

/* Queues frame f of mode m on its endpoint with an idle packet after every 8 packets. */
static void queue_frame(const struct kin_mode *m, const uint8_t *data, uint32_t f, uint8_t *seq, uint32_t ts)
{
    for (uint32_t i = 0; i < synth_n_pkts(m); i++) {
        uint32_t len = synth_packet(m, data, f, i, (*seq)++, ts + i, pkt);
        fake_iso_queue(m->ep, pkt, len, 0);
        if (i % 8 == 7) fake_iso_queue(m->ep, pkt, 0, 0);
    }
}

static const uint8_t *load_depth(void)
{
    static uint8_t buf[422400];
    const char *dir = test_shared_data();
    if (!dir || strlen(dir) > 4000) return NULL;
    char path[4200];
    snprintf(path, sizeof path, "%.4000s/kinect/webnect/depth.11bit.raw", dir);
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t n = fread(buf, 1, sizeof buf, f);
    fclose(f);
    return n == sizeof buf ? buf : NULL;
}

TEST(start_submits_iso_then_writes_registers)
{
    CHECK_EQ_INT(open_streams(KIN_DEPTH_11BIT, KIN_VIDEO_BAYER), 0);
    if (!dev) SKIP("open failed");
    CHECK_EQ_INT(kin_start_streams(dev), 0);
    /* iso on 0x82 submitted after the 4 open commands, before any register write; 0x81 after depth's 7 */
    CHECK(strstr(fake_ops, "iso_start:130@4 ") != NULL);
    CHECK(strstr(fake_ops, "iso_start:129@11 ") != NULL);
    CHECK_EQ_INT(fake_iso_in_flight(0x82), 16);
    uint16_t w[32][2];
    static const uint16_t want[][2] = { { 0x105, 0 }, { 0x06, 0 }, { 0x12, 3 }, { 0x13, 1 }, { 0x14, 0x1E }, { 0x06, 2 },
                                        { 0x17, 0 }, { 0x0C, 0 }, { 0x0D, 1 }, { 0x0E, 0x1E }, { 0x05, 1 }, { 0x47, 0 } };
    int n = fake_reg_writes(w, 32);
    CHECK_EQ_INT(n, 12);
    for (int i = 0; i < n && i < 12; i++) { CHECK_EQ_INT(w[i][0], want[i][0]); CHECK_EQ_INT(w[i][1], want[i][1]); }
    int cb0 = fake_iso_callbacks;
    CHECK_EQ_INT(kin_stop_streams(dev), 0);
    n = fake_reg_writes(w, 32);
    CHECK_EQ_INT(n, 14);
    CHECK(w[12][0] == 0x05 && w[12][1] == 0 && w[13][0] == 0x06 && w[13][1] == 0);
    CHECK_EQ_INT(fake_iso_in_flight(0x82) + fake_iso_in_flight(0x81), 0);
    CHECK_EQ_INT(fake_iso_callbacks - cb0, 32); /* every cancelled transfer called back */
    CHECK_EQ_INT(kin_dev_gone(dev), 0);     /* our own cancellation is not a disconnect */
    kin_close(dev);
}

TEST(frames_flow_to_the_consumer_without_allocation)
{
    CHECK_EQ_INT(open_streams(KIN_DEPTH_11BIT, KIN_VIDEO_BAYER), 0);
    if (!dev) SKIP("open failed");
    CHECK_EQ_INT(kin_start_streams(dev), 0);
    const struct kin_mode *dm = kin_mode_get(KIN_DEPTH_11BIT), *vm = kin_mode_get(KIN_VIDEO_BAYER);
    const uint8_t *real = load_depth();
    uint8_t dseq = 17, vseq = 250;
    queue_frame(dm, NULL, 0, &dseq, 1000);
    queue_frame(dm, real, 1, &dseq, 2000);
    queue_frame(vm, NULL, 5, &vseq, 3000);
    n_allocs = 0;
    for (int i = 0; i < 100 && (fake_iso_queued(0x82) || fake_iso_queued(0x81)); i++) CHECK_EQ_INT(kin_poll(dev, 10), 0);
    struct kin_frame fd, fv;
    CHECK_EQ_INT(kin_frame_get(dev, KIN_STREAM_DEPTH, &fd), 0);
    CHECK_EQ_INT(kin_frame_get(dev, KIN_STREAM_VIDEO, &fv), 0);
    CHECK_EQ_INT(n_allocs, 0); /* packets -> frames -> consumer allocate nothing */
    CHECK_EQ_INT(fd.info->frame_seq, 2); /* the newest; frame 1 went back as stale */
    CHECK_EQ_INT(fd.info->timestamp, 2000 + 241);
    CHECK_EQ_INT(fd.info->damaged, 0);
    CHECK_EQ_INT(fd.bytes, 422400);
    if (real) {
        CHECK(memcmp(fd.data, real, 422400) == 0);
        static uint16_t d[640 * 480];
        kin_unpack11(fd.data, fd.bytes, d, 640 * 480);
        int none = 0;
        for (int i = 0; i < 640 * 480; i++) none += d[i] == 2047;
        CHECK_EQ_INT(none, 20258);
    } else {
        NOTE("real depth frame absent: synthetic payload only");
        CHECK(fd.data[0] == synth_byte(1, 0, 0));
    }
    CHECK(fv.data[1907] == synth_byte(5, 0, 1907) && fv.data[161 * 1908 + 11] == synth_byte(5, 161, 11));
    struct kin_stream_stats st;
    kin_stats(dev, KIN_STREAM_DEPTH, &st);
    CHECK_EQ_INT(st.frames_complete, 2);
    CHECK_EQ_INT(st.frames_stale, 1);
    CHECK_EQ_INT(st.pkts_ok, 2 * 242);
    CHECK(st.pkts_idle >= 60);
    CHECK_EQ_INT(kin_frame_get(dev, KIN_STREAM_DEPTH, &fd), -EAGAIN);
    kin_frame_release(dev, KIN_STREAM_DEPTH, &fd);
    kin_frame_release(dev, KIN_STREAM_VIDEO, &fv);
    const struct kin_reg *r = kin_registration(dev);
    CHECK(r != NULL);
    if (r) CHECK_EQ_INT(r->raw_to_mm[800], 1193);
    kin_close(dev);
}

/* kin_settings.depth_u16: the depth slot holds the raw values kin_depth_decode gives for the wire
 * frame (the real webnect frame when present), the packet path still allocates nothing, and the
 * arena figure covers the larger slots. */
TEST(unpacked_depth_delivery)
{
    fx_1414();
    struct kin_settings s = fx_settings();
    s.depth_u16 = 1;
    size_t used0 = fx_arena.used;
    dev = NULL;
    CHECK_EQ_INT(kin_open(NULL, NULL, 0, &s, KIN_DEPTH_11BIT, KIN_VIDEO_BAYER, &fx_arena, &dev), 0);
    if (!dev) SKIP("open failed");
    size_t used = fx_arena.used - used0, bound = kin_arena_bytes(&s, KIN_DEPTH_11BIT, KIN_VIDEO_BAYER);
    CHECK(used <= bound && used >= bound / 2);
    CHECK_EQ_INT(kin_start_streams(dev), 0);
    const struct kin_mode *dm = kin_mode_get(KIN_DEPTH_11BIT);
    const uint8_t *real = load_depth();
    static uint8_t synth[422400];
    for (uint32_t i = 0; i < synth_n_pkts(dm); i++)
        for (uint32_t j = 0; j < dm->pkt_data && i * dm->pkt_data + j < sizeof synth; j++)
            synth[i * dm->pkt_data + j] = synth_byte(3, i, j);
    const uint8_t *wire = real ? real : synth;
    uint8_t dseq = 9;
    queue_frame(dm, wire, 3, &dseq, 1000);
    n_allocs = 0;
    for (int i = 0; i < 100 && fake_iso_queued(0x82); i++) CHECK_EQ_INT(kin_poll(dev, 10), 0);
    struct kin_frame fd;
    CHECK_EQ_INT(kin_frame_get(dev, KIN_STREAM_DEPTH, &fd), 0);
    CHECK_EQ_INT(n_allocs, 0);
    CHECK_EQ_INT(fd.bytes, 640 * 480 * 2);
    CHECK(kin_frame_raw_u16(&fd));
    CHECK_EQ_INT(fd.info->damaged, 0);
    static uint16_t want[640 * 480];
    CHECK_EQ_INT(kin_depth_decode_scalar(NULL, wire, sizeof synth, fd.info, want, NULL, NULL), 0);
    CHECK(memcmp(fd.data, want, sizeof want) == 0);
    if (real) {
        int none = 0;
        for (int i = 0; i < 640 * 480; i++) none += ((const uint16_t *)(const void *)fd.data)[i] == 2047;
        CHECK_EQ_INT(none, 20258);
    } else NOTE("real depth frame absent: synthetic payload only");
    kin_frame_release(dev, KIN_STREAM_DEPTH, &fd);
    kin_close(dev);
}

/* The consumer blocks on the driver's eventfd: nothing before a delivery, ready after one, drained
 * by the wait itself; another fd wakes it too. kin_open takes no more than kin_arena_bytes says. */
TEST(frame_wait_and_arena_figure)
{
    fx_1414();
    struct kin_settings s = fx_settings();
    size_t used0 = fx_arena.used;
    dev = NULL;
    CHECK_EQ_INT(kin_open(NULL, NULL, 0, &s, KIN_DEPTH_11BIT, KIN_VIDEO_BAYER, &fx_arena, &dev), 0);
    if (!dev) SKIP("open failed");
    size_t used = fx_arena.used - used0, bound = kin_arena_bytes(&s, KIN_DEPTH_11BIT, KIN_VIDEO_BAYER);
    NOTE("kin_open took %zu bytes, kin_arena_bytes says %zu", used, bound);
    CHECK(used <= bound);
    CHECK(used >= bound / 2); /* a bound, not a guess: the iso slot bound (3072) is the only slack */
    CHECK_EQ_INT(kin_start_streams(dev), 0);
    CHECK_EQ_INT(kin_frame_wait(dev, -1, 0), -ETIMEDOUT);
    uint8_t dseq = 3;
    queue_frame(kin_mode_get(KIN_DEPTH_11BIT), NULL, 0, &dseq, 1000);
    for (int i = 0; i < 100 && fake_iso_queued(0x82); i++) kin_poll(dev, 10);
    CHECK_EQ_INT(kin_frame_wait(dev, -1, 1000), 0);
    struct kin_frame f;
    CHECK_EQ_INT(kin_frame_get(dev, KIN_STREAM_DEPTH, &f), 0);
    kin_frame_release(dev, KIN_STREAM_DEPTH, &f);
    CHECK_EQ_INT(kin_frame_wait(dev, -1, 0), -ETIMEDOUT); /* the wake-up was consumed */
    int other = eventfd(1, EFD_CLOEXEC);
    CHECK_EQ_INT(kin_frame_wait(dev, other, 1000), 1);
    close(other);
    kin_close(dev);
}

TEST(device_gone_while_streaming)
{
    CHECK_EQ_INT(open_streams(KIN_DEPTH_11BIT, KIN_MODE_NONE), 0);
    if (!dev) SKIP("open failed");
    CHECK_EQ_INT(kin_start_streams(dev), 0);
    const struct kin_mode *dm = kin_mode_get(KIN_DEPTH_11BIT);
    uint8_t seq = 0;
    for (uint32_t i = 0; i < 100; i++) {
        uint32_t len = synth_packet(dm, NULL, 0, i, seq++, i, pkt);
        fake_iso_queue(0x82, pkt, len, 0);
    }
    CHECK_EQ_INT(kin_poll(dev, 10), 0);
    fake_fault.gone = 1;
    kin_poll(dev, 10); /* transfers come back with -ENODEV */
    CHECK_EQ_INT(kin_dev_gone(dev), 1);
    CHECK_EQ_INT(kin_poll(dev, 10), -ENODEV);
    CHECK_EQ_INT(dev->s[0].running, 0);
    struct kin_stream_stats st;
    kin_stats(dev, KIN_STREAM_DEPTH, &st);
    CHECK_EQ_INT(st.frames_dropped, 1); /* the half frame is not delivered */
    CHECK_EQ_INT(st.pkts_ok, 100);
    CHECK_EQ_INT(kin_start_streams(dev), -ENODEV);
    kin_close(dev);
    CHECK(strstr(fake_ops, "release:0.0") == NULL); /* nothing sent to a vanished device */
}

TEST(unasked_cancellation_means_disconnect)
{
    CHECK_EQ_INT(open_streams(KIN_MODE_NONE, KIN_VIDEO_IR), 0);
    if (!dev) SKIP("open failed");
    CHECK_EQ_INT(kin_start_streams(dev), 0);
    uint16_t w[16][2];
    int n = fake_reg_writes(w, 16);
    CHECK_EQ_INT(n, 6);
    CHECK(w[4][0] == 0x05 && w[4][1] == 3);
    fake_iso_fail_next(0x81, -ECONNRESET);
    kin_poll(dev, 10);
    CHECK_EQ_INT(kin_dev_gone(dev), 1);
    kin_close(dev);
}

TEST(high_res_ir_quirk_and_refusal)
{
    CHECK_EQ_INT(open_streams(KIN_DEPTH_11BIT, KIN_VIDEO_IR_HI), 0);
    if (!dev) SKIP("open failed");
    /* depth starts first, so the IR 1280x1024 start is refused (firmware quirk needs depth idle) */
    CHECK_EQ_INT(kin_start_streams(dev), -EBUSY);
    CHECK_EQ_INT(dev->s[0].running, 0);
    kin_close(dev);
    CHECK_EQ_INT(open_streams(KIN_MODE_NONE, KIN_VIDEO_IR_HI), 0);
    CHECK_EQ_INT(kin_start_streams(dev), 0);
    uint16_t w[16][2];
    int n = fake_reg_writes(w, 16);
    CHECK_EQ_INT(n, 10);
    CHECK(w[0][0] == 0x13 && w[2][0] == 0x06 && w[2][1] == 2 && w[3][0] == 0x06 && w[3][1] == 0);
    CHECK(w[5][0] == 0x1A && w[5][1] == 2 && w[8][0] == 0x05 && w[8][1] == 3);
    kin_close(dev);
}

TEST(iso_layout_from_endpoint_or_fallback)
{
    fx_1414();
    fake_max_iso = -1; /* endpoint cannot say: 1920 */
    struct kin_settings s = fx_settings();
    s.iso_xfers = 8;
    s.iso_pkts = 32;
    CHECK_EQ_INT(kin_open(NULL, NULL, 0, &s, KIN_DEPTH_10BIT, KIN_MODE_NONE, &fx_arena, &dev), 0);
    if (!dev) SKIP("open failed");
    CHECK_EQ_INT(kin_start_streams(dev), 0);
    CHECK_EQ_INT(fake_iso_in_flight(0x82), 8);
    const struct kin_mode *m = kin_mode_get(KIN_DEPTH_10BIT);
    uint8_t seq = 3;
    queue_frame(m, NULL, 9, &seq, 77);
    for (int i = 0; i < 50 && fake_iso_queued(0x82); i++) kin_poll(dev, 0);
    struct kin_frame f;
    CHECK_EQ_INT(kin_frame_get(dev, KIN_STREAM_DEPTH, &f), 0);
    CHECK_EQ_INT(f.info->n_pkts, 220);
    CHECK(f.data[219 * 1748 + 1187] == synth_byte(9, 219, 1187));
    CHECK(kin_registration(dev) == NULL); /* tables only for 11-bit depth */
    kin_frame_release(dev, KIN_STREAM_DEPTH, &f);
    kin_close(dev);
}

int main(void)
{
    avb_log_set_level(AVB_LOG_ERROR);
    if (!getenv("TEST_VERBOSE")) avb_log_threshold = -1;
    RUN(start_submits_iso_then_writes_registers);
    RUN(frames_flow_to_the_consumer_without_allocation);
    RUN(frame_wait_and_arena_figure);
    RUN(unpacked_depth_delivery);
    RUN(device_gone_while_streaming);
    RUN(unasked_cancellation_means_disconnect);
    RUN(high_res_ir_quirk_and_refusal);
    RUN(iso_layout_from_endpoint_or_fallback);
    return test_summary();
}
