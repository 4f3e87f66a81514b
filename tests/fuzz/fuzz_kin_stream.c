/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the isochronous packet state machine (drivers/kinect/kin_stream.c).
 * Input: byte 0 picks the stream (bit 0: depth/video) and the damage policy (bit 1: mark/drop);
 * then 5 bytes per packet, so a whole frame (242 depth packets) fits in 1.2 kB:
 *   b0 bits 0-2 position (0 raw bytes, 1 start, 2 middle, 5 end, others as given), bit 3 bad magic,
 *      bits 4-7 sequence offset - 8 from the expected next; b1 USB status (0 ok, else -b1);
 *   b2-b3 LE packet length in bytes (header included, 0..2047); b4 fill byte of the payload (and
 *      the timestamp's low byte). Position 0 sends the header bytes as they are: b4 repeated.
 * Delivered frames are checked: the slot is one of ours and every byte of it readable. */
#include <stdlib.h>
#include "fuzz_common.h"
#include "kinect/kin_stream.h"
#include "kinect/kin_wire.h"

static uint8_t *slots[2];
static int next_slot;
static const struct kin_mode *mode;

static uint8_t *acq(void *ctx) { (void)ctx; uint8_t *s = slots[next_slot]; next_slot ^= 1; return s; }
static void deliver(void *ctx, uint8_t *buf, const struct kin_frame_info *info)
{
    (void)ctx;
    if (buf != slots[0] && buf != slots[1]) abort();
    if (info->damaged_pkts > mode->frame_bytes / mode->pkt_data + 1) abort();
    volatile uint8_t sum = buf[mode->frame_bytes - 1];
    (void)sum;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int init;
    if (!init) {
        fz_quiet();
        init = 1;
    }
    if (size < 1) return 0;
    mode = kin_mode_get((data[0] & 1) ? KIN_VIDEO_BAYER : KIN_DEPTH_11BIT);
    if (!mode) return 0;
    for (int i = 0; i < 2 && !slots[i]; i++) slots[i] = malloc(1u << 20); /* once: larger than any frame */
    struct kin_sm sm;
    struct kin_sm_sink sink = { acq, deliver, NULL };
    if (kin_sm_init(&sm, mode, (data[0] & 2) ? KIN_DAMAGE_DROP : KIN_DAMAGE_MARK, &sink)) return 0;
    kin_sm_start(&sm);
    uint8_t base = mode->stream == KIN_STREAM_DEPTH ? KIN_PKT_STREAM_DEPTH : KIN_PKT_STREAM_VIDEO;
    static uint8_t pkt[2048];
    uint8_t seq = 0;
    for (size_t p = 1; p + 5 <= size; p += 5) {
        const uint8_t *r = data + p;
        uint32_t len = ((uint32_t)r[2] | (uint32_t)r[3] << 8) & 2047;
        memset(pkt, r[4], len);
        if ((r[0] & 7) && len >= KIN_PKT_HDR_BYTES) {
            uint8_t s = (uint8_t)(seq + (r[0] >> 4) - 8);
            pkt[0] = 'R'; pkt[1] = (r[0] & 8) ? 'X' : 'B'; pkt[2] = 0;
            pkt[3] = (uint8_t)(base | (r[0] & 7)); pkt[4] = 0; pkt[5] = s;
            pkt[6] = (uint8_t)(len >> 8); pkt[7] = (uint8_t)len;
            pkt[8] = r[4]; pkt[9] = 0; pkt[10] = 0; pkt[11] = 0x10;
            seq = (uint8_t)(s + 1);
        }
        kin_sm_packet(&sm, pkt, len, r[1] ? -(int)r[1] : 0);
    }
    kin_sm_stop(&sm);
    return 0;
}
