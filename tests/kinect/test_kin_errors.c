/* SPDX-License-Identifier: Apache-2.0 */
/* test_kin_errors.c — the USB failures a kiosk meets, over the fake backend: the camera interface
 * busy after an unclean exit (retried, then a message naming the usbfs node and how to find the
 * holder), ENOMEM at stream start (a message naming usbfs_memory_mb with what the streams need), and
 * isochronous resubmissions failing (warned; once every transfer is lost the stream is declared dead:
 * kin_poll returns the error, so the loop ends instead of idling). */
#include <errno.h>

#include "../support/test.h"
#include "core/log.h"
#include "kin_fixture.h"
#include "kin_synth.h"
#include "kinect/kin_priv.h"

static char logbuf[16384];
static void sink(void *ctx, int level, const char *line, int len)
{
    (void)ctx; (void)level;
    size_t n = strlen(logbuf);
    if (n + (size_t)len + 1 < sizeof logbuf) { memcpy(logbuf + n, line, (size_t)len); logbuf[n + (size_t)len] = 0; }
}
static struct kin_dev *dev;
static int open_depth(unsigned claim_busy_ms)
{
    fx_1414();
    struct kin_settings s = fx_settings();
    s.claim_busy_ms = claim_busy_ms;
    logbuf[0] = 0;
    dev = NULL;
    return kin_open(NULL, NULL, 0, &s, KIN_DEPTH_11BIT, KIN_MODE_NONE, &fx_arena, &dev);
}

TEST(busy_interface_is_retried_then_claimed)
{
    fx_1414();
    fake_fault.claim_busy = 2; /* the predecessor lets go after two tries */
    struct kin_settings s = fx_settings();
    s.claim_busy_ms = 2000;
    logbuf[0] = 0;
    dev = NULL;
    CHECK_EQ_INT(kin_open(NULL, NULL, 0, &s, KIN_DEPTH_11BIT, KIN_MODE_NONE, &fx_arena, &dev), 0);
    CHECK(strstr(logbuf, "interface 0 busy; retrying") != NULL);
    CHECK(strstr(logbuf, "claimed after 500 ms") != NULL);
    if (dev) kin_close(dev);
}

TEST(busy_interface_for_good_names_the_holder_hunt)
{
    fx_1414();
    fake_fault.claim_busy = 1000;
    struct kin_settings s = fx_settings();
    s.claim_busy_ms = 500;
    logbuf[0] = 0;
    dev = NULL;
    CHECK_EQ_INT(kin_open(NULL, NULL, 0, &s, KIN_DEPTH_11BIT, KIN_MODE_NONE, &fx_arena, &dev), -EBUSY);
    CHECK(dev == NULL);
    NOTE("%s", strstr(logbuf, "E kinect") ? strstr(logbuf, "E kinect") : logbuf);
    CHECK(strstr(logbuf, "still busy after 500 ms") != NULL);
    CHECK(strstr(logbuf, "fuser -v /dev/bus/usb/001/005") != NULL); /* the camera's bus 1, address 5 */
    CHECK(strstr(fake_ops, "close:0") != NULL);                     /* the handle is not leaked */
}

TEST(enomem_at_stream_start_names_usbfs_memory_mb)
{
    CHECK_EQ_INT(open_depth(0), 0);
    if (!dev) SKIP("open failed");
    fake_fault.iso_start_err = -ENOMEM;
    CHECK_EQ_INT(kin_start_streams(dev), -ENOMEM);
    NOTE("%s", logbuf);
    CHECK(strstr(logbuf, "/sys/module/usbcore/parameters/usbfs_memory_mb") != NULL);
    CHECK(strstr(logbuf, "refused with ENOMEM") != NULL);
    CHECK(strstr(logbuf, "about 0.9 MiB for 2 streams of 16 x 16 x 1920 bytes") != NULL);
    CHECK_EQ_INT(dev->s[0].running, 0);
    /* the next start works (nothing was left half started) */
    CHECK_EQ_INT(kin_start_streams(dev), 0);
    kin_close(dev);
}

static void queue_packets(int n)
{
    static uint8_t pkt[2048];
    const struct kin_mode *dm = kin_mode_get(KIN_DEPTH_11BIT);
    static uint8_t seq;
    for (int i = 0; i < n; i++) {
        uint32_t len = synth_packet(dm, NULL, 0, (uint32_t)i % synth_n_pkts(dm), seq++, (uint32_t)i, pkt);
        fake_iso_queue(0x82, pkt, len, 0);
    }
}

TEST(failed_resubmits_warn_then_kill_the_stream)
{
    CHECK_EQ_INT(open_depth(0), 0);
    if (!dev) SKIP("open failed");
    CHECK_EQ_INT(kin_start_streams(dev), 0);
    /* 5 of 16 transfers fail to resubmit: warned once, the stream goes on with 11 */
    fake_fault.resubmit_fail = 5;
    fake_fault.resubmit_err = -EIO;
    queue_packets(16 * 8);
    CHECK_EQ_INT(kin_poll(dev, 0), 0);
    CHECK_EQ_INT(kin_dev_failed(dev), 0);
    CHECK_EQ_INT(fake_iso_in_flight(0x82), 11);
    CHECK(strstr(logbuf, "isochronous resubmit on ep 0x82 failed: errno 5 (1 of 16 transfers lost)") != NULL);
    /* the remaining 11 fail with ENOMEM: the stream is dead, kin_poll says why */
    logbuf[0] = 0;
    fake_fault.resubmit_fail = 11;
    fake_fault.resubmit_err = -ENOMEM;
    queue_packets(16 * 11);
    kin_poll(dev, 0);
    CHECK_EQ_INT(fake_iso_in_flight(0x82), 0);
    CHECK_EQ_INT(kin_dev_failed(dev), -ENOMEM);
    CHECK_EQ_INT(kin_poll(dev, 0), -ENOMEM);
    CHECK_EQ_INT(kin_dev_gone(dev), 0);
    CHECK(strstr(logbuf, "usbfs_memory_mb") != NULL);
    kin_close(dev);
}

int main(void)
{
    avb_log_set_sink(sink, NULL);
    RUN(busy_interface_is_retried_then_claimed);
    RUN(busy_interface_for_good_names_the_holder_hunt);
    RUN(enomem_at_stream_start_names_usbfs_memory_mb);
    RUN(failed_resubmits_warn_then_kill_the_stream);
    return test_summary();
}
