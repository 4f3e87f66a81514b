/* SPDX-License-Identifier: Apache-2.0 */
/* replay_answer.c — control and bulk requests answered like the recorded device. The wire numbers
 * (opcodes, registers, motor requests) are the driver's, from kinect/kin_wire.h: the shim answers
 * the very requests the driver sends, so both must agree by construction.
 *
 * Camera commands (docs/reference/kinect-v1-protocol.md#camera-commands): a control OUT 0x40/0 carrying 'GM' is matched against
 * the recorded commands of that device, most specific first: an unused command with the same payload,
 * an unused one with the same key, then a used one with the same payload, then a used one with the
 * same key. The key is the parameter id for 0x16 (resolution/fps differ between drivers) and the
 * register for 0x02 reads and 0x95 CMOS access; 0x03 register writes and 0x04 need no key (any
 * recorded one is acknowledged, whatever the register). The next control IN 0xC0/0 returns that
 * reply with its tag (bytes 6-7) rewritten to the request's tag and its recorded length. Register
 * writes also start/stop the iso streams: 0x06<-2 depth on 0x82, 0x05<-1/3 video/IR on 0x81, <-0 stop.
 * A camera with no recorded commands at all (the other Kinects of a capture) borrows the answers of
 * a recorded camera, so it can be opened (it streams nothing).
 * Other control requests: a recorded exchange with the same setup bytes (in order, the last one
 * repeated), else standard descriptors, else motor defaults (LED/tilt accepted, 10-byte state with
 * the last tilt), else OUT accepted, IN stalled. */
#include <errno.h>
#include <string.h>
#include "replay/replay.h"
#include "core/log.h"

#define ACCEL_1G KIN_COUNTS_PER_G /* the motor's rest reading on Y */

static int errno_to_libusb(int32_t s)
{
    switch (s) {
    case 0: return 0;
    case -EPIPE: return LIBUSB_ERROR_PIPE;
    case -ENODEV: case -ESHUTDOWN: return LIBUSB_ERROR_NO_DEVICE;
    case -ETIMEDOUT: return LIBUSB_ERROR_TIMEOUT;
    case -EOVERFLOW: return LIBUSB_ERROR_OVERFLOW;
    default: return LIBUSB_ERROR_IO;
    }
}

static int gm_key_word(uint16_t cmd)
{
    switch (cmd) {
    case KIN_OP_ALGO_PARAMS: case KIN_OP_READ_REG: return 0;
    case KIN_OP_CMOS: return 1;
    case KIN_OP_WRITE_REG: case KIN_OP_FIXED_PARAMS: return -1; /* no key */
    default: return -2; /* exact payload only */
    }
}

static int gm_same_key(const struct rp_gm *g, const uint8_t *pl, uint16_t plen, int kw)
{
    if (kw == -1) return 1;
    if (kw < 0) return 0;
    uint16_t o = (uint16_t)(2 * kw);
    return plen >= o + 2 && g->plen >= o + 2 && avb_le16(pl + o) == avb_le16(g->payload + o);
}

static struct rp_gm *gm_find(struct libusb_device *d, uint16_t cmd, const uint8_t *pl, uint16_t plen)
{
    int kw = gm_key_word(cmd);
    for (int pass = 0; pass < 4; pass++) {
        int want_unused = pass < 2, exact = !(pass & 1);
        for (uint32_t i = 0; i < d->n_gm; i++) {
            struct rp_gm *g = &d->gm[i];
            if (g->cmd != cmd || !g->has_reply || (want_unused && g->used)) continue;
            if (exact ? (g->plen == plen && !memcmp(g->payload, pl, plen)) : gm_same_key(g, pl, plen, kw)) return g;
        }
    }
    return NULL;
}

static int answer_gm_out(struct libusb_device *d, const uint8_t *data, uint16_t len)
{
    uint16_t cmd = avb_le16(data + KIN_CMD_OFF_CMD), tag = avb_le16(data + KIN_CMD_OFF_TAG);
    uint16_t plen = (uint16_t)(len - KIN_CMD_HDR_BYTES);
    const uint8_t *pl = data + KIN_CMD_HDR_BYTES;
    if (cmd == KIN_OP_WRITE_REG && plen >= 4) {
        uint16_t reg = avb_le16(pl), val = avb_le16(pl + 2);
        if (reg == KIN_REG_DEPTH_CTL) rp_stream_set(d, KIN_EP_DEPTH, val != KIN_DEPTH_CTL_STOP);
        if (reg == KIN_REG_VIDEO_CTL) rp_stream_set(d, KIN_EP_VIDEO, val != KIN_VIDEO_CTL_STOP);
    }
    struct rp_gm *g = gm_find(d, cmd, pl, plen);
    int borrowed = 0;
    for (int i = 0; !g && i < rp.n_devs; i++) /* a camera recorded without its open (a second Kinect) */
        if (&rp.devs[i] != d && rp.devs[i].kind == RP_KIND_CAMERA && d->n_gm == 0 &&
            (g = gm_find(&rp.devs[i], cmd, pl, plen)) != NULL) borrowed = 1;
    if (!g) {
        rp.st.gm_unmatched++;
        LOG_W("replay", "%s: no recorded reply to camera command 0x%02x (first word 0x%04x, %u payload bytes)",
              rp.path, cmd, plen >= 2 ? avb_le16(pl) : 0, plen);
        d->reply_state = -1;
        return len;
    }
    rp.st.gm_matched++;
    if (!borrowed) g->used = 1;
    if (g->out_status != 0 && g->out_status != 1) return errno_to_libusb(g->out_status);
    if (g->in_status != 0) { d->reply_state = -1; return len; }
    memcpy(d->reply, g->reply, g->rlen);
    d->reply_len = g->rlen;
    if (g->rlen >= KIN_CMD_HDR_BYTES) {
        avb_put_le16(d->reply + KIN_CMD_OFF_CMD, cmd);
        avb_put_le16(d->reply + KIN_CMD_OFF_TAG, tag);
    }
    d->reply_state = 1;
    return len;
}

static int answer_gm_in(struct libusb_device *d, uint8_t *data, uint16_t len)
{
    int st = d->reply_state;
    d->reply_state = 0;
    if (st == 0) return 0; /* nothing pending: the device answers "not ready" */
    if (st < 0) return LIBUSB_ERROR_PIPE;
    uint16_t n = d->reply_len < len ? d->reply_len : len;
    memcpy(data, d->reply, n);
    return n;
}

static int answer_descriptor(struct libusb_device *d, const uint8_t *s, uint8_t *data, uint16_t len)
{
    uint8_t type = s[3], idx = s[2], buf[256];
    uint32_t n = 0;
    if (type == LIBUSB_DT_DEVICE) {
        const struct libusb_device_descriptor *dd = &d->desc;
        uint8_t t[18] = { 18, 1, (uint8_t)dd->bcdUSB, (uint8_t)(dd->bcdUSB >> 8), dd->bDeviceClass,
                          dd->bDeviceSubClass, dd->bDeviceProtocol, dd->bMaxPacketSize0,
                          (uint8_t)dd->idVendor, (uint8_t)(dd->idVendor >> 8), (uint8_t)dd->idProduct,
                          (uint8_t)(dd->idProduct >> 8), (uint8_t)dd->bcdDevice, (uint8_t)(dd->bcdDevice >> 8),
                          dd->iManufacturer, dd->iProduct, dd->iSerialNumber, dd->bNumConfigurations };
        memcpy(buf, t, n = 18);
    } else if (type == LIBUSB_DT_CONFIG && idx == 0) {
        n = d->raw_config_len;
        if (n > len) n = len;
        memcpy(data, d->raw_config, n);
        return (int)n;
    } else if (type == LIBUSB_DT_STRING) {
        if (idx == 0) { uint8_t t[4] = { 4, 3, 0x09, 0x04 }; memcpy(buf, t, n = 4); } /* en-US */
        else if (idx < RP_MAX_STRINGS && d->str[idx][0]) {
            size_t k = strlen(d->str[idx]);
            n = (uint32_t)(2 + 2 * k);
            buf[0] = (uint8_t)n; buf[1] = 3;
            for (size_t i = 0; i < k; i++) { buf[2 + 2 * i] = (uint8_t)d->str[idx][i]; buf[3 + 2 * i] = 0; }
        } else return LIBUSB_ERROR_PIPE;
    } else return LIBUSB_ERROR_PIPE;
    if (n > len) n = len;
    memcpy(data, buf, n);
    return (int)n;
}

static int answer_motor_default(struct libusb_device *d, const uint8_t *s, uint8_t *data, uint16_t len)
{
    uint8_t rt = s[0], rq = s[1];
    if (rt == KIN_MOTOR_RT_OUT && rq == KIN_MOTOR_SET_LED) { d->led = s[2]; return 0; }
    if (rt == KIN_MOTOR_RT_OUT && rq == KIN_MOTOR_SET_TILT) { d->tilt_half_deg = (int16_t)avb_le16(s + 2); return 0; }
    if (rt == KIN_MOTOR_RT_IN && rq == KIN_MOTOR_GET_STATE) {
        uint8_t t[KIN_MOTOR_STATE_BYTES] = { 0 };
        avb_put_be16(t + KIN_MOTOR_STATE_ACCEL + 2, ACCEL_1G); /* accel y, big-endian */
        t[KIN_MOTOR_STATE_TILT] = (uint8_t)(int8_t)d->tilt_half_deg;
        uint16_t n = len < KIN_MOTOR_STATE_BYTES ? len : KIN_MOTOR_STATE_BYTES;
        memcpy(data, t, n);
        return n;
    }
    if (rt == KIN_MOTOR_RT_IN && rq == KIN_MOTOR_READY && len >= 1) { data[0] = KIN_MOTOR_READY_VAL; return 1; }
    return 1000000; /* not a motor request */
}

int rp_answer_control(struct libusb_device *d, const uint8_t s[8], uint8_t *data)
{
    uint16_t len = avb_le16(s + 6);
    int in = s[0] & 0x80;
    if (d->gone) return LIBUSB_ERROR_NO_DEVICE;
    if (s[0] == KIN_CMD_RT_OUT && s[1] == KIN_CMD_REQ && len >= KIN_CMD_HDR_BYTES && data[0] == KIN_CMD_MAGIC0 &&
        data[1] == KIN_CMD_MAGIC1)
        return answer_gm_out(d, data, len);
    if (s[0] == KIN_CMD_RT_IN && s[1] == KIN_CMD_REQ && d->kind == RP_KIND_CAMERA) return answer_gm_in(d, data, len);
    /* a recorded exchange with the same setup: the first unused, else the last one */
    struct rp_ctl *hit = NULL;
    for (uint32_t i = 0; i < d->n_ctl; i++) {
        struct rp_ctl *c = &d->ctl[i];
        if (c->ep || c->is_gm || c->status == 1 || memcmp(c->setup, s, 6)) continue;
        hit = c;
        if (!c->used) break;
    }
    if (hit && !(s[0] == 0x80 && s[1] == LIBUSB_REQUEST_GET_DESCRIPTOR)) {
        rp.st.ctl_matched++;
        hit->used = 1;
        if (hit->status == -ENODEV || hit->status == -ESHUTDOWN) { rp_device_gone(d); return LIBUSB_ERROR_NO_DEVICE; }
        if (hit->status) return errno_to_libusb(hit->status);
        if (!in) return len;
        uint32_t n = hit->in_len < len ? hit->in_len : len;
        if (n) memcpy(data, hit->in, n);
        return (int)n;
    }
    if (s[0] == 0x80 && s[1] == LIBUSB_REQUEST_GET_DESCRIPTOR) { rp.st.ctl_default++; return answer_descriptor(d, s, data, len); }
    if ((s[0] & 0x60) == 0) { rp.st.ctl_default++; return in ? LIBUSB_ERROR_PIPE : 0; } /* other standard requests */
    if (d->kind == RP_KIND_MOTOR) {
        int r = answer_motor_default(d, s, data, len);
        if (r != 1000000) { rp.st.ctl_default++; return r; }
    }
    rp.st.ctl_unmatched++;
    LOG_D("replay", "%s: no recorded answer to control %02x %02x %04x %04x len %u on bus %u addr %u", rp.path,
          s[0], s[1], avb_le16(s + 2), avb_le16(s + 4), len, d->bus, d->addr);
    return in ? LIBUSB_ERROR_PIPE : len;
}

/* The 1473/K4W motor protocol on the audio device (docs/reference/kinect-v1-protocol.md
 * #motor-over-the-audio-device): a command of five u32 LE words (magic, tag, arg1, cmd, arg2) on
 * bulk OUT; the device answers on bulk IN with the data of a state read (104 bytes) and then a
 * 12-byte status (magic, tag, 0). */

static void bulk_queue(struct libusb_device *d, const uint8_t *b, uint16_t n)
{
    if (d->bulk_n >= 2) return;
    int i = (d->bulk_head + d->bulk_n++) % 2;
    memcpy(d->bulk_q[i], b, n);
    d->bulk_len[i] = n;
}

static void alt_command(struct libusb_device *d, const uint8_t *c, int len)
{
    uint32_t tag = avb_le32(c + KIN_ALT_OFF_TAG), cmd = avb_le32(c + KIN_ALT_OFF_CMD);
    uint32_t arg2 = len >= KIN_ALT_CMD_BYTES ? avb_le32(c + KIN_ALT_OFF_ARG2) : 0;
    uint8_t b[RP_BULK_REPLY];
    d->bulk_n = 0;
    if (cmd == KIN_ALT_TILT) d->tilt_half_deg = (int16_t)(2 * (int32_t)arg2);
    if (cmd == KIN_ALT_STATE) {
        memset(b, 0, sizeof b);
        avb_put_le32(b + KIN_ALT_STATE_ACCEL, 0);                  /* accel x, y, z */
        avb_put_le32(b + KIN_ALT_STATE_ACCEL + 4, ACCEL_1G);
        avb_put_le32(b + KIN_ALT_STATE_ACCEL + 8, 0);
        avb_put_le32(b + KIN_ALT_STATE_TILT, (uint32_t)(int32_t)(d->tilt_half_deg / 2)); /* whole degrees */
        bulk_queue(d, b, RP_BULK_REPLY);
    }
    avb_put_le32(b, KIN_ALT_RPL_MAGIC);
    avb_put_le32(b + KIN_ALT_OFF_TAG, tag);
    avb_put_le32(b + KIN_ALT_OFF_STATUS, 0);
    bulk_queue(d, b, KIN_ALT_RPL_BYTES);
    d->reply_tag = tag;
}

int rp_answer_bulk(struct libusb_device *d, uint8_t ep, uint8_t *data, int len, int *done)
{
    *done = 0;
    if (d->gone) return LIBUSB_ERROR_NO_DEVICE;
    if (!(ep & 0x80)) { /* OUT: the device takes it */
        if (len >= KIN_ALT_STATE_CMD_BYTES && avb_le32(data) == KIN_ALT_CMD_MAGIC) alt_command(d, data, len);
        *done = len;
        return 0;
    }
    for (uint32_t i = 0; i < d->n_ctl; i++) { /* recorded completions of this endpoint, in order */
        struct rp_ctl *c = &d->ctl[i];
        if (c->ep != ep || c->used) continue;
        c->used = 1;
        if (d->bulk_n) { d->bulk_head = (uint8_t)((d->bulk_head + 1) % 2); d->bulk_n--; } /* stay in step */
        if (c->status == -ENODEV || c->status == -ESHUTDOWN) { rp_device_gone(d); return LIBUSB_ERROR_NO_DEVICE; }
        if (c->status) return errno_to_libusb(c->status);
        int n = (int)c->in_len < len ? (int)c->in_len : len;
        if (n > 0) memcpy(data, c->in, (size_t)n);
        if (n >= KIN_ALT_RPL_BYTES && avb_le32(data) == KIN_ALT_RPL_MAGIC)
            avb_put_le32(data + KIN_ALT_OFF_TAG, d->reply_tag); /* the request's tag */
        *done = n;
        return 0;
    }
    if (d->bulk_n) {
        int i = d->bulk_head, n = d->bulk_len[i] < len ? d->bulk_len[i] : len;
        memcpy(data, d->bulk_q[i], (size_t)n);
        d->bulk_head = (uint8_t)((d->bulk_head + 1) % 2);
        d->bulk_n--;
        rp.st.ctl_default++;
        *done = n;
        return 0;
    }
    return LIBUSB_ERROR_TIMEOUT; /* nothing (more) recorded on this endpoint */
}
