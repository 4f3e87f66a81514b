/* SPDX-License-Identifier: Apache-2.0 */
/* kin_motor.c — LED, tilt and accelerometer: 1414 motor device control requests, or the 1473/K4W
 * audio device's bulk protocol once its firmware runs (docs/reference/kinect-v1-protocol.md
 * #motor-device-1414 and #motor-over-the-audio-device; the numbers: kin_wire.h). */
#include <errno.h>
#include <string.h>

#include "core/log.h"
#include "kinect/kin_priv.h"

#define ALT_BUF 512       /* bulk IN buffer of a status read (12 bytes expected) */
#define ALT_STATE_BUF 256 /* bulk IN buffer of a state read (104 bytes expected) */

/* -errno when the 1473/K4W path cannot work, with the reason logged once per call. */
static int alt_ready(struct kin_dev *dev)
{
    if (!dev->desc.has_audio) {
        LOG_E("kinect", "%s: motor/LED/accelerometer go through the audio device, which was not found",
              kin_model_name(dev->desc.model));
        return -ENODEV;
    }
    if (!dev->desc.audio_fw_running) {
        LOG_E("kinect", "%s: the audio device's firmware is not loaded (it shows %u interface(s), running firmware shows "
              ">= 2); motor, LED and accelerometer need audios.bin uploaded first (libfreenect's loader/fwfetcher)",
              kin_model_name(dev->desc.model), dev->desc.audio.num_interfaces);
        return -EOPNOTSUPP;
    }
    if (!dev->audio) {
        LOG_E("kinect", "%s: audio device not opened (open_motor off, or its claim failed)", kin_model_name(dev->desc.model));
        return -ENODEV;
    }
    return 0;
}

static int alt_status(struct kin_dev *dev, uint32_t tag)
{
    int got = 0;
    int r = usb_bulk(dev->audio, KIN_EP_AUDIO_BULK_IN, dev->mbuf, ALT_BUF, &got, KIN_ALT_TIMEOUT_MS);
    if (r) { LOG_E("kinect", "audio motor reply: bulk IN: %s", usb_strerror(r)); return r; }
    if (got != KIN_ALT_RPL_BYTES) {
        LOG_E("kinect", "audio motor reply: %d bytes (expected %d)", got, KIN_ALT_RPL_BYTES);
        return -EPROTO;
    }
    if (avb_le32(dev->mbuf) != KIN_ALT_RPL_MAGIC) {
        LOG_E("kinect", "audio motor reply: magic 0x%08x (expected 0x%08x)", avb_le32(dev->mbuf), KIN_ALT_RPL_MAGIC);
        return -EPROTO;
    }
    if (avb_le32(dev->mbuf + KIN_ALT_OFF_TAG) != tag) /* libfreenect does not check it either: warn only */
        LOG_W("kinect", "audio motor reply: tag %u (sent %u)", avb_le32(dev->mbuf + KIN_ALT_OFF_TAG), tag);
    if (avb_le32(dev->mbuf + KIN_ALT_OFF_STATUS) != 0) {
        LOG_E("kinect", "audio motor reply: status %u (expected 0)", avb_le32(dev->mbuf + KIN_ALT_OFF_STATUS));
        return -EIO;
    }
    return 0;
}

static int alt_cmd(struct kin_dev *dev, uint32_t cmd, uint32_t arg1, uint32_t arg2, int len)
{
    int r = alt_ready(dev);
    if (r) return r;
    uint32_t tag = dev->alt_tag++;
    avb_put_le32(dev->mbuf, KIN_ALT_CMD_MAGIC);
    avb_put_le32(dev->mbuf + KIN_ALT_OFF_TAG, tag);
    avb_put_le32(dev->mbuf + KIN_ALT_OFF_ARG1, arg1);
    avb_put_le32(dev->mbuf + KIN_ALT_OFF_CMD, cmd);
    avb_put_le32(dev->mbuf + KIN_ALT_OFF_ARG2, arg2);
    int got = 0;
    r = usb_bulk(dev->audio, KIN_EP_AUDIO_BULK_OUT, dev->mbuf, len, &got, KIN_ALT_TIMEOUT_MS);
    if (r) { LOG_E("kinect", "audio motor cmd 0x%x: bulk OUT: %s", cmd, usb_strerror(r)); return r; }
    return (int)tag;
}

int kin_set_led(struct kin_dev *dev, enum kin_led led)
{
    if (dev->desc.model == KIN_MODEL_1414) {
        if (!dev->motor) { LOG_E("kinect", "LED: motor device (045e:02b0) not opened"); return -ENODEV; }
        /* wValue = the LED code: enum kin_led has the 1414's values */
        int r = usb_control(dev->motor, KIN_MOTOR_RT_OUT, KIN_MOTOR_SET_LED, (uint16_t)led, 0, NULL, 0, dev->set.cmd_timeout_ms);
        return r < 0 ? r : 0;
    }
    /* 1473/K4W have four codes; yellow and the others show green (as libfreenect) */
    uint32_t code = led == KIN_LED_OFF ? KIN_ALT_LED_OFF : led == KIN_LED_BLINK_GREEN ? KIN_ALT_LED_BLINK_GREEN
                    : led == KIN_LED_RED ? KIN_ALT_LED_RED : KIN_ALT_LED_GREEN;
    int tag = alt_cmd(dev, KIN_ALT_LED, 0, code, KIN_ALT_CMD_BYTES);
    return tag < 0 ? tag : alt_status(dev, (uint32_t)tag);
}

int kin_set_tilt(struct kin_dev *dev, int deg)
{
    if (deg < -KIN_TILT_MAX_DEG || deg > KIN_TILT_MAX_DEG) {
        if (dev->desc.model != KIN_MODEL_1414) {
            LOG_E("kinect", "tilt %d degrees outside -%d..%d", deg, KIN_TILT_MAX_DEG, KIN_TILT_MAX_DEG);
            return -EINVAL;
        }
        deg = deg < 0 ? -KIN_TILT_MAX_DEG : KIN_TILT_MAX_DEG; /* 1414: clamped like libfreenect */
    }
    if (dev->desc.model == KIN_MODEL_1414) {
        if (!dev->motor) { LOG_E("kinect", "tilt: motor device (045e:02b0) not opened"); return -ENODEV; }
        int r = usb_control(dev->motor, KIN_MOTOR_RT_OUT, KIN_MOTOR_SET_TILT, (uint16_t)(int16_t)(2 * deg), 0, NULL, 0,
                            dev->set.cmd_timeout_ms); /* wValue in half degrees */
        return r < 0 ? r : 0;
    }
    int tag = alt_cmd(dev, KIN_ALT_TILT, 0, (uint32_t)(int32_t)deg, KIN_ALT_CMD_BYTES);
    return tag < 0 ? tag : alt_status(dev, (uint32_t)tag);
}

int kin_motor_state(struct kin_dev *dev, struct kin_motor_state *st)
{
    memset(st, 0, sizeof *st);
    if (dev->desc.model == KIN_MODEL_1414) {
        if (!dev->motor) { LOG_E("kinect", "accelerometer: motor device (045e:02b0) not opened"); return -ENODEV; }
        int r = usb_control(dev->motor, KIN_MOTOR_RT_IN, KIN_MOTOR_GET_STATE, 0, 0, dev->mbuf, KIN_MOTOR_STATE_BYTES,
                            dev->set.cmd_timeout_ms);
        if (r < 0) return r;
        if (r != KIN_MOTOR_STATE_BYTES) {
            LOG_E("kinect", "motor state: %d bytes (expected %d)", r, KIN_MOTOR_STATE_BYTES);
            return -EPROTO;
        }
        const uint8_t *b = dev->mbuf;
        for (int i = 0; i < 3; i++) st->accel[i] = (int16_t)avb_be16(b + KIN_MOTOR_STATE_ACCEL + 2 * i);
        st->tilt_half_deg = (int8_t)b[KIN_MOTOR_STATE_TILT];
        st->status = b[KIN_MOTOR_STATE_STATUS];
        return 0;
    }
    /* arg1 = the reply bytes wanted; only the first 16 bytes of the command are sent */
    int tag = alt_cmd(dev, KIN_ALT_STATE, KIN_ALT_STATE_BYTES, 0, KIN_ALT_STATE_CMD_BYTES);
    if (tag < 0) return tag;
    int got = 0;
    int r = usb_bulk(dev->audio, KIN_EP_AUDIO_BULK_IN, dev->mbuf, ALT_STATE_BUF, &got, KIN_ALT_TIMEOUT_MS);
    if (r) { LOG_E("kinect", "audio motor state: bulk IN: %s", usb_strerror(r)); return r; }
    if (got < KIN_ALT_STATE_TILT + 4) {
        LOG_E("kinect", "audio motor state: %d bytes (expected %d)", got, KIN_ALT_STATE_BYTES);
        return -EPROTO;
    }
    for (int i = 0; i < 3; i++) st->accel[i] = (int16_t)avb_le32(dev->mbuf + KIN_ALT_STATE_ACCEL + 4 * i);
    st->tilt_half_deg = (int8_t)((int8_t)avb_le32(dev->mbuf + KIN_ALT_STATE_TILT) * 2); /* whole degrees, doubled as LF */
    return alt_status(dev, (uint32_t)tag);
}
