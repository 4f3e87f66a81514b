/* SPDX-License-Identifier: Apache-2.0 */
/* kin_camera.c — open-time calibration sequence, stream start/stop register sequences
 * (docs/reference/kinect-v1-protocol.md#camera-commands, #start-and-stop-sequences). Streams start
 * like libfreenect: iso transfers first, then the register writes. */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "core/log.h"
#include "kinect/kin_priv.h"

#define KIN_USBFS_MEMORY_MB "/sys/module/usbcore/parameters/usbfs_memory_mb"

/* Firmware quirk before high-res IR: start and stop depth once. */
static const struct kin_regval depth_cycle[] = {
    { KIN_REG_DEPTH_RES, KIN_RES_640 }, { KIN_REG_DEPTH_FPS, KIN_FPS_30 },
    { KIN_REG_DEPTH_CTL, KIN_DEPTH_CTL_START }, { KIN_REG_DEPTH_CTL, KIN_DEPTH_CTL_STOP } };
static const struct kin_regval depth_stop[] = { { KIN_REG_DEPTH_CTL, KIN_DEPTH_CTL_STOP } };
static const struct kin_regval video_stop[] = { { KIN_REG_VIDEO_CTL, KIN_VIDEO_CTL_STOP } };

/* cmd 0x16 (OPCODE_ALGORITHM_PARAMS): param id, format 0, resolution 1 (640x480), 30 fps, offset 0. */
static int algo_param(struct kin_dev *dev, uint16_t param, int want, const char *what)
{
    const uint16_t w[KIN_ALGO_WORDS] = { param, 0, KIN_ALGO_RES_640, KIN_FPS_30, 0 };
    uint8_t p[2 * KIN_ALGO_WORDS];
    for (int i = 0; i < KIN_ALGO_WORDS; i++) avb_put_le16(p + 2 * i, w[i]);
    int r = kin_cmd(dev, KIN_OP_ALGO_PARAMS, p, sizeof p, dev->rbuf, KIN_CMD_IBUF);
    if (r < 0) return r;
    if (r != want) {
        LOG_E("kinect", "%s (cmd 0x16 param 0x%02x): reply payload %d bytes (expected %d)", what, param, r, want);
        return -EPROTO;
    }
    return 0;
}

int kin_cam_fetch_calib(struct kin_dev *dev)
{
    struct kin_calib *c = &dev->cal;
    memset(c, 0, sizeof *c);
    const uint8_t *v = dev->rbuf + KIN_ALGO_PREFIX;
    int r = algo_param(dev, KIN_ALGO_PAD_INFO, KIN_RPL_PAD_INFO, "pad info");
    if (r) return r;
    c->pad_start_lines = avb_le16(v);
    c->pad_end_lines = avb_le16(v + 2);
    c->pad_cropping_lines = avb_le16(v + 4);

    const uint8_t zero[2 * KIN_ALGO_WORDS] = { 0 }; /* offset 0 */
    int want = dev->desc.model == KIN_MODEL_1414 ? KIN_FIXED_PARAMS_1414 : KIN_FIXED_PARAMS_NEWER;
    r = kin_cmd(dev, KIN_OP_FIXED_PARAMS, zero, sizeof zero, dev->rbuf, KIN_CMD_IBUF);
    if (r < 0) return r;
    if (r != want) {
        LOG_E("kinect", "fixed params (cmd 0x04): reply payload %d bytes (expected %d for a %s)", r, want,
              kin_model_name(dev->desc.model));
        return -EPROTO;
    }
    c->fixed_params_len = (uint16_t)r;
    const uint8_t *zp = dev->rbuf + KIN_FIXED_ZERO_PLANE; /* 4 LE floats */
    c->zp.emitter_dist_f32 = avb_le32(zp);
    c->zp.rcmos_dist_f32 = avb_le32(zp + 4);
    c->zp.ref_dist_f32 = avb_le32(zp + 8);
    c->zp.ref_pixel_f32 = avb_le32(zp + 12);

    r = algo_param(dev, KIN_ALGO_REGISTRATION, KIN_RPL_REGISTRATION, "registration params");
    if (r) return r;
    int32_t rv[29]; /* after the prefix: 29 LE int32 in struct kin_reg_params order */
    _Static_assert(sizeof(struct kin_reg_params) == sizeof rv, "29 int32 registration params");
    _Static_assert(KIN_ALGO_PREFIX + sizeof rv == KIN_RPL_REGISTRATION, "registration reply size");
    for (unsigned i = 0; i < AVB_COUNTOF(rv); i++) rv[i] = (int32_t)avb_le32(v + 4 * i);
    memcpy(&c->reg, rv, sizeof rv);

    r = algo_param(dev, KIN_ALGO_CONST_SHIFT, KIN_RPL_CONST_SHIFT, "const shift");
    if (r) return r;
    c->const_shift = avb_le16(v);
    LOG_I("kinect", "calibration: pad %u/%u/%u, const_shift %u, zero plane 0x%08x 0x%08x 0x%08x 0x%08x",
          c->pad_start_lines, c->pad_end_lines, c->pad_cropping_lines, c->const_shift, c->zp.emitter_dist_f32,
          c->zp.rcmos_dist_f32, c->zp.ref_dist_f32, c->zp.ref_pixel_f32);
    return 0;
}

void kin_explain_iso_error(const struct kin_dev *dev, const struct kin_strm *s, int err, const char *when)
{
    const struct kin_settings *k = &dev->set;
    if (err != -ENOMEM) {
        LOG_E("kinect", "%s: isochronous %s on ep 0x%02x failed: %s (%u of %u transfers lost)", s->mode->name, when,
              s->mode->ep, usb_strerror(err), s->xfers_lost, k->iso_xfers);
        return;
    }
    /* usbfs charges every submitted transfer against one limit for all its users: the refusal says
     * nothing about free RAM (libusb issues #956, #119) */
    char cur[48] = "unreadable here";
    FILE *f = fopen(KIN_USBFS_MEMORY_MB, "r");
    if (f) {
        if (fgets(cur, sizeof cur - 4, f)) { cur[strcspn(cur, "\n")] = 0; strcat(cur, " MiB"); }
        fclose(f);
    }
    uint32_t slot = dev->iso_slot ? dev->iso_slot : KIN_ISO_SLOT_BYTES;
    double need_mib = 2.0 * k->iso_xfers * k->iso_pkts * slot / (1024.0 * 1024.0);
    LOG_E("kinect", "%s: isochronous %s on ep 0x%02x refused with ENOMEM: the usbfs memory limit %s is %s "
          "(shared by every usbfs user; the Kinect needs about %.1f MiB for 2 streams of %u x %u x %u bytes), not "
          "the RAM: raise it with `echo 64 > %s` or usbcore.usbfs_memory_mb=64 on the kernel command line "
          "(board/common/avatarbox-usbfs.conf)", s->mode->name, when, s->mode->ep, KIN_USBFS_MEMORY_MB, cur,
          need_mib, k->iso_xfers, k->iso_pkts, slot, KIN_USBFS_MEMORY_MB);
}

int kin_cam_start(struct kin_dev *dev, struct kin_strm *s)
{
    const struct kin_mode *m = s->mode;
    if (m->quirk_depth_cycle) {
        if (atomic_load(&dev->s[KIN_STREAM_DEPTH].running)) {
            LOG_E("kinect", "mode %s: refused while depth is streaming (firmware quirk)", m->name);
            return -EBUSY;
        }
        int r = kin_write_regs(dev, depth_cycle, AVB_COUNTOF(depth_cycle));
        if (r) return r;
    }
    kin_pool_reset(&s->pool);
    kin_sm_start(&s->sm);
    atomic_store(&s->stopping, 0);
    s->xfers_lost = 0;
    int r = usb_iso_start(s->iso);
    if (r) {
        kin_explain_iso_error(dev, s, r, "submit at stream start");
        kin_sm_stop(&s->sm);
        return r;
    }
    atomic_store(&s->running, 1);
    r = kin_write_regs(dev, m->start, m->n_start);
    if (r) {
        LOG_E("kinect", "mode %s: start register sequence failed", m->name);
        atomic_store(&s->stopping, 1);
        atomic_store(&s->running, 0);
        usb_iso_stop(s->iso, (int)dev->set.stop_timeout_ms);
        kin_sm_stop(&s->sm);
    }
    return r;
}

int kin_cam_stop(struct kin_dev *dev, struct kin_strm *s)
{
    if (!atomic_load(&s->running)) return 0;
    atomic_store(&s->stopping, 1);             /* cancellations from now on are ours */
    if (!atomic_exchange(&s->running, 0)) return 0; /* another thread is stopping it */
    int r = 0;
    if (!atomic_load(&dev->gone)) {
        if (s->mode->stream == KIN_STREAM_DEPTH) r = kin_write_regs(dev, depth_stop, AVB_COUNTOF(depth_stop));
        else r = kin_write_regs(dev, video_stop, AVB_COUNTOF(video_stop));
    }
    int r2 = usb_iso_stop(s->iso, (int)dev->set.stop_timeout_ms);
    kin_sm_stop(&s->sm); /* no callback of this stream runs any more */
    kin_publish_stats(s);
    return r ? r : r2;
}
