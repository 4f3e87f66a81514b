/* SPDX-License-Identifier: Apache-2.0 */
/* kin_cmd.c — the 'GM'/'RB' command channel on EP0 and register access
 * (docs/reference/kinect-v1-protocol.md#camera-commands; the numbers: kin_wire.h). */
#include <errno.h>
#include <string.h>
#include <time.h>

#include "core/log.h"
#include "kinect/kin_priv.h"

static void sleep_us(unsigned us)
{
    struct timespec ts = { (time_t)(us / 1000000), (long)(us % 1000000) * 1000 };
    nanosleep(&ts, NULL);
}

int kin_cmd(struct kin_dev *dev, uint16_t cmd, const uint8_t *payload, uint16_t plen, uint8_t *reply, uint16_t rmax)
{
    if ((plen & 1) || KIN_CMD_HDR + plen > KIN_CMD_OBUF) {
        LOG_E("kinect", "cmd 0x%02x: payload of %u bytes (must be even and <= %u)", cmd, plen, KIN_CMD_OBUF - KIN_CMD_HDR);
        return -EINVAL;
    }
    if (!dev->cam) return -ENODEV;
    uint16_t tag = dev->cam_tag;
    uint8_t *o = dev->obuf;
    o[KIN_CMD_OFF_MAGIC] = KIN_CMD_MAGIC0;
    o[KIN_CMD_OFF_MAGIC + 1] = KIN_CMD_MAGIC1;
    avb_put_le16(o + KIN_CMD_OFF_LEN, (uint16_t)(plen / 2)); /* in 16-bit words */
    avb_put_le16(o + KIN_CMD_OFF_CMD, cmd);
    avb_put_le16(o + KIN_CMD_OFF_TAG, tag);
    if (plen) memcpy(o + KIN_CMD_HDR, payload, plen);
    unsigned to = dev->set.cmd_timeout_ms;
    int r = usb_control(dev->cam, KIN_CMD_RT_OUT, KIN_CMD_REQ, 0, 0, o, (uint16_t)(KIN_CMD_HDR + plen), to);
    if (r < 0) {
        LOG_E("kinect", "cmd 0x%02x tag %u: control OUT failed: %s", cmd, tag, usb_strerror(r));
        return r;
    }
    if (r != KIN_CMD_HDR + plen) {
        LOG_E("kinect", "cmd 0x%02x tag %u: control OUT sent %d of %u bytes", cmd, tag, r, KIN_CMD_HDR + plen);
        return -EIO;
    }
    unsigned tries = dev->set.cmd_read_tries ? dev->set.cmd_read_tries : 1;
    unsigned t;
    for (t = 0; t < tries; t++) {
        r = usb_control(dev->cam, KIN_CMD_RT_IN, KIN_CMD_REQ, 0, 0, dev->ibuf, KIN_CMD_IBUF, to);
        if (r < 0) {
            LOG_E("kinect", "cmd 0x%02x tag %u: control IN failed: %s", cmd, tag, usb_strerror(r));
            return r;
        }
        if (r != 0 && r != KIN_CMD_IBUF) break; /* 0: not ready; 512: xHCI junk length */
        if (dev->set.cmd_retry_us) sleep_us(dev->set.cmd_retry_us);
    }
    if (t == tries) {
        LOG_E("kinect", "cmd 0x%02x tag %u: no reply after %u reads (each 0 or 512 bytes)", cmd, tag, tries);
        return -ETIMEDOUT;
    }
    const uint8_t *in = dev->ibuf;
    if (r < KIN_CMD_HDR) {
        LOG_E("kinect", "cmd 0x%02x tag %u: reply of %d bytes is shorter than the 8-byte header", cmd, tag, r);
        return -EPROTO;
    }
    if (in[KIN_CMD_OFF_MAGIC] != KIN_RPL_MAGIC0 || in[KIN_CMD_OFF_MAGIC + 1] != KIN_RPL_MAGIC1) {
        LOG_E("kinect", "cmd 0x%02x tag %u: reply magic 0x%02x 0x%02x is not 'RB'", cmd, tag, in[0], in[1]);
        return -EPROTO;
    }
    if (avb_le16(in + KIN_CMD_OFF_CMD) != cmd) {
        LOG_E("kinect", "cmd 0x%02x tag %u: reply cmd field is 0x%02x", cmd, tag, avb_le16(in + KIN_CMD_OFF_CMD));
        return -EPROTO;
    }
    if (avb_le16(in + KIN_CMD_OFF_TAG) != tag) {
        LOG_E("kinect", "cmd 0x%02x tag %u: reply tag field is %u", cmd, tag, avb_le16(in + KIN_CMD_OFF_TAG));
        return -EPROTO;
    }
    if (avb_le16(in + KIN_CMD_OFF_LEN) * 2u != (unsigned)(r - KIN_CMD_HDR)) {
        LOG_E("kinect", "cmd 0x%02x tag %u: reply length field %u words != %d payload bytes", cmd, tag,
              avb_le16(in + KIN_CMD_OFF_LEN), r - KIN_CMD_HDR);
        return -EPROTO;
    }
    if (r - KIN_CMD_HDR > rmax) {
        LOG_E("kinect", "cmd 0x%02x tag %u: reply payload %d bytes > %u expected", cmd, tag, r - KIN_CMD_HDR, rmax);
        return -EMSGSIZE;
    }
    if (reply) memcpy(reply, in + KIN_CMD_HDR, (size_t)(r - KIN_CMD_HDR));
    dev->cam_tag++;
    return r - KIN_CMD_HDR;
}

int kin_read_reg(struct kin_dev *dev, uint16_t reg, uint16_t *val)
{
    uint8_t p[2], rep[KIN_RPL_READ_REG];
    avb_put_le16(p, reg);
    int r = kin_cmd(dev, KIN_OP_READ_REG, p, 2, rep, sizeof rep);
    if (r < 0) return r;
    if (r != KIN_RPL_READ_REG) {
        LOG_E("kinect", "read reg 0x%04x: reply payload %d bytes (expected 4)", reg, r);
        return -EPROTO;
    }
    *val = avb_le16(rep + 2); /* the second word is the value */
    return 0;
}

int kin_write_reg(struct kin_dev *dev, uint16_t reg, uint16_t val)
{
    uint8_t p[4], rep[KIN_RPL_WRITE_REG];
    avb_put_le16(p, reg);
    avb_put_le16(p + 2, val);
    LOG_D("kinect", "write reg 0x%04x <- 0x%04x", reg, val);
    int r = kin_cmd(dev, KIN_OP_WRITE_REG, p, 4, rep, sizeof rep);
    if (r < 0) return r;
    if (r != KIN_RPL_WRITE_REG) {
        LOG_E("kinect", "write reg 0x%04x: reply payload %d bytes (expected 2)", reg, r);
        return -EPROTO;
    }
    if (avb_le16(rep) != 0) {
        LOG_E("kinect", "write reg 0x%04x <- 0x%04x: device status 0x%04x (expected 0)", reg, val, avb_le16(rep));
        return -EIO;
    }
    return 0;
}

int kin_write_regs(struct kin_dev *dev, const struct kin_regval *rv, unsigned n)
{
    for (unsigned i = 0; i < n; i++) {
        int r = kin_write_reg(dev, rv[i].reg, rv[i].val);
        if (r) return r;
    }
    return 0;
}

static int cmos(struct kin_dev *dev, uint16_t reg, uint16_t val, int write, uint16_t *out)
{
    uint8_t p[6], rep[KIN_RPL_CMOS];
    avb_put_le16(p, 1); /* one register */
    avb_put_le16(p + 2, (uint16_t)(write ? (reg | KIN_CMOS_WRITE) : (reg & (KIN_CMOS_WRITE - 1))));
    avb_put_le16(p + 4, write ? val : 0);
    int r = kin_cmd(dev, KIN_OP_CMOS, p, 6, rep, sizeof rep);
    if (r < 0) return r;
    if (r != KIN_RPL_CMOS) {
        LOG_E("kinect", "cmos reg 0x%04x: reply payload %d bytes (expected 6)", reg, r);
        return -EPROTO;
    }
    if (out) *out = avb_le16(rep + 4); /* the third word is the value */
    return 0;
}

int kin_read_cmos(struct kin_dev *dev, uint16_t reg, uint16_t *val) { return cmos(dev, reg, 0, 0, val); }
int kin_write_cmos(struct kin_dev *dev, uint16_t reg, uint16_t val) { return cmos(dev, reg, val, 1, NULL); }
