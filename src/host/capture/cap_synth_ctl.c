/* SPDX-License-Identifier: Apache-2.0 */
/* cap_synth_ctl.c — the control side of a synthetic Kinect capture: USB descriptors of the camera,
 * motor and audio devices, the camera's GM/RB command exchanges at open time, and the register
 * writes that start and stop the streams. Order and contents: docs/capture-format.md section 3;
 * protocol facts: docs/reference/kinect-v1-protocol.md. The numbers here are the synthesiser's own
 * copy, independent of the driver's kinect/kin_wire.h on purpose (cap_synth.h says why). */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "capture/cap_synth_int.h"
#include "core/bytes.h"
#include "core/log.h"

/* Real factory calibration of a Kinect 1414, as read from the device over USB: the 29 registration
 * values (cmd 0x16 param 0x40, freenect_reg_info order), zero plane and const shift. Source: a
 * public libfreenect-era registration prototype that dumped them from a device ("RegistrationInfo
 * RegData = { 2048330528, 1964, 56, ... }", with dPlanePixelSize 0.1042, nPlaneDsr 120,
 * planeDcl 7.5, constShift 200 and the note that the device reports DCmos-RCmos 2.3); found
 * through the project's code search corpus (file ids 31198625221 and 31303797638; the index did
 * not name the repository). Pad info 0/0/0 as in the same source. */
const struct cap_kinect_calib cap_kinect_1414_calib = {
    .reg = { 2048330528, 1964, 56, -26, 600, 6161, -13, 2825, 684, 5, 6434, 10062, 130801, 0, 0,
             170, 136, 2095986, 890, 763, 2096378, 134215474, 134217093, 134216989, 134216925, 0,
             134216984, 0, 134214659 },
    .pad = { 0, 0, 0 },
    .zero_plane = { 7.5f, 2.3f, 120.0f, 0.1042f },
    .const_shift = 200,
};

#define VID_MICROSOFT 0x045e
#define PID_MOTOR 0x02b0
#define PID_AUDIO 0x02ad
#define PID_AUDIO_K4W 0x02c3  /* K4W audio running the final-SDK firmware */
#define PID_CAMERA 0x02ae
#define PID_CAMERA_K4W 0x02bf
#define BCD_1414 0x010B       /* libfreenect: a 02ae camera with 0x010B is a 1414 */
#define BCD_OTHER 0x010C      /* any other value means 1473 (assumed value) */
#define ISO_WMAXPACKET 0x0BC0 /* 960 bytes, 1 additional transaction: 1920 per microframe */
#define GM_REPLY_WLENGTH 0x200
#define FIXED_PARAMS_1414 322
#define FIXED_PARAMS_NEWER 334
#define ZERO_PLANE_OFFSET 94  /* of the cmd 0x04 reply payload */
#define LANG_EN_US 0x0409

static uint8_t *pool_take(struct ctl_script *s, unsigned n)
{
    if (s->used + n > CTL_POOL_BYTES) return NULL;
    uint8_t *p = s->pool + s->used;
    s->used += (n + 1u) & ~1u;
    return p;
}

static struct ctl_step *add_step(struct ctl_script *s, uint8_t kind, uint8_t stream)
{
    if (s->n >= CTL_MAX_STEPS) return NULL;
    struct ctl_step *st = &s->steps[s->n++];
    memset(st, 0, sizeof *st);
    st->kind = kind;
    st->stream = stream;
    return st;
}

static int add_xfer(struct ctl_script *s, uint8_t dev, uint8_t req_type, uint8_t req, uint16_t wvalue,
                    uint16_t windex, uint16_t wlength, const uint8_t *data, uint16_t len)
{
    struct ctl_step *st = add_step(s, CTL_XFER, 0);
    if (!st) return -ENOSPC;
    st->devnum = dev;
    uint8_t su[8] = { req_type, req, (uint8_t)wvalue, (uint8_t)(wvalue >> 8), (uint8_t)windex,
                      (uint8_t)(windex >> 8), (uint8_t)wlength, (uint8_t)(wlength >> 8) };
    memcpy(st->setup, su, 8);
    st->data = data;
    st->len = len;
    return 0;
}


/* ------------------------------------------------------------------ descriptors */
struct devinfo {
    uint8_t devnum;
    uint16_t pid, bcd;
    const char *product;
    const char *serial; /* NULL: iSerialNumber 0 */
    int kind;           /* 0 motor, 1 audio, 2 camera */
};

static uint8_t *endpoint(uint8_t *p, uint8_t addr, uint8_t attr, uint16_t maxp, uint8_t interval)
{
    uint8_t e[7] = { 7, 5, addr, attr, (uint8_t)maxp, (uint8_t)(maxp >> 8), interval };
    memcpy(p, e, 7);
    return p + 7;
}
static uint8_t *interface(uint8_t *p, uint8_t num, uint8_t alt, uint8_t neps)
{
    uint8_t d[9] = { 9, 4, num, alt, neps, 0xFF, 0xFF, 0xFF, 0 }; /* vendor class */
    memcpy(p, d, 9);
    return p + 9;
}

/* Writes the full configuration descriptor into p (max 96 bytes); returns its length. */
static uint16_t config_desc(uint8_t *p, const struct devinfo *d, int k4w)
{
    uint8_t *q = p + 9;
    uint8_t n_if = 1;
    if (d->kind == 0) {
        q = interface(q, 0, 0, 0);
    } else if (d->kind == 1) {
        n_if = 2;
        q = interface(q, 0, 0, 2);
        q = endpoint(q, 0x01, 0x02, 512, 0);   /* bulk OUT: motor/LED on 1473/K4W, firmware */
        q = endpoint(q, 0x81, 0x02, 512, 0);   /* bulk IN: status replies */
        q = interface(q, 1, 0, 2);
        q = endpoint(q, 0x82, 0x01, 524, 1);   /* iso IN: 524-byte microphone blocks */
        q = endpoint(q, 0x02, 0x01, 76, 1);    /* iso OUT: 76-byte speaker packets */
    } else if (!k4w) {
        q = interface(q, 0, 0, 2);
        q = endpoint(q, CAP_EP_VIDEO, 0x01, ISO_WMAXPACKET, 1);
        q = endpoint(q, CAP_EP_DEPTH, 0x01, ISO_WMAXPACKET, 1);
    } else {
        q = interface(q, 0, 0, 0);             /* K4W: streams only in alt setting 1 */
        q = interface(q, 0, 1, 2);
        q = endpoint(q, CAP_EP_VIDEO, 0x01, ISO_WMAXPACKET, 1);
        q = endpoint(q, CAP_EP_DEPTH, 0x01, ISO_WMAXPACKET, 1);
    }
    uint16_t total = (uint16_t)(q - p);
    uint8_t c[9] = { 9, 2, (uint8_t)total, (uint8_t)(total >> 8), n_if, 1, 0, 0xC0, 0xFA };
    memcpy(p, c, 9); /* self-powered (the Kinect's own supply), 500 mA */
    return total;
}

static const uint8_t *string_desc(struct ctl_script *s, const char *str, uint16_t *len)
{
    size_t n = strlen(str);
    if (n > 126) n = 126;
    uint8_t *p = pool_take(s, (unsigned)(2 + 2 * n));
    if (!p) return NULL;
    p[0] = (uint8_t)(2 + 2 * n);
    p[1] = 3;
    for (size_t i = 0; i < n; i++) { p[2 + 2 * i] = (uint8_t)str[i]; p[3 + 2 * i] = 0; }
    *len = (uint16_t)(2 + 2 * n);
    return p;
}

static int enumerate(struct ctl_script *s, const struct devinfo *d, int k4w)
{
    uint8_t *dd = pool_take(s, 18);
    uint8_t *cd = pool_take(s, 96);
    if (!dd || !cd) return -ENOSPC;
    uint8_t dev[18] = { 18, 1, 0x00, 0x02, 0, 0, 0, 64, (uint8_t)VID_MICROSOFT, VID_MICROSOFT >> 8,
                        (uint8_t)d->pid, (uint8_t)(d->pid >> 8), (uint8_t)d->bcd, (uint8_t)(d->bcd >> 8),
                        1, 2, (uint8_t)(d->serial ? 3 : 0), 1 };
    memcpy(dd, dev, 18);
    uint16_t total = config_desc(cd, d, k4w);
    int rc = 0;
    rc |= add_xfer(s, d->devnum, 0x80, 6, 0x0100, 0, 18, dd, 18);
    rc |= add_xfer(s, d->devnum, 0x80, 6, 0x0200, 0, 9, cd, 9);
    rc |= add_xfer(s, d->devnum, 0x80, 6, 0x0200, 0, total, cd, total);
    static const uint8_t langs[4] = { 4, 3, (uint8_t)LANG_EN_US, LANG_EN_US >> 8 };
    rc |= add_xfer(s, d->devnum, 0x80, 6, 0x0300, 0, 255, langs, 4);
    const char *strs[3] = { "Microsoft", d->product, d->serial };
    for (int i = 0; i < 3 && !rc; i++) {
        if (!strs[i]) continue;
        uint16_t len;
        const uint8_t *sd = string_desc(s, strs[i], &len);
        if (!sd) return -ENOSPC;
        rc |= add_xfer(s, d->devnum, 0x80, 6, (uint16_t)(0x0300 | (i + 1)), LANG_EN_US, 255, sd, len);
    }
    return rc ? -ENOSPC : 0;
}

/* ------------------------------------------------------------------ camera commands */
/* One GM command and its RB reply: an OUT transfer then an IN transfer (wLength 512). */
static int command(struct ctl_script *s, uint8_t dev, uint16_t cmd, uint16_t *tag, const uint16_t *words,
                   unsigned nwords, const uint8_t *reply, uint16_t reply_len)
{
    uint16_t out_len = (uint16_t)(8 + 2 * nwords), in_len = (uint16_t)(8 + reply_len);
    uint8_t *o = pool_take(s, out_len), *in = pool_take(s, in_len);
    if (!o || !in) return -ENOSPC;
    o[0] = 'G'; o[1] = 'M';
    avb_put_le16(o + 2, (uint16_t)nwords);
    avb_put_le16(o + 4, cmd);
    avb_put_le16(o + 6, *tag);
    for (unsigned i = 0; i < nwords; i++) avb_put_le16(o + 8 + 2 * i, words[i]);
    in[0] = 'R'; in[1] = 'B';
    avb_put_le16(in + 2, (uint16_t)(reply_len / 2));
    avb_put_le16(in + 4, cmd);
    avb_put_le16(in + 6, *tag);
    if (reply_len) memcpy(in + 8, reply, reply_len);
    (*tag)++;
    if (add_xfer(s, dev, 0x40, 0, 0, 0, out_len, o, out_len)) return -ENOSPC;
    return add_xfer(s, dev, 0xC0, 0, 0, 0, GM_REPLY_WLENGTH, in, in_len);
}

static int write_reg(struct ctl_script *s, uint8_t dev, uint16_t *tag, uint16_t reg, uint16_t val)
{
    static const uint8_t ok[2] = { 0, 0 };
    uint16_t w[2] = { reg, val };
    return command(s, dev, 0x03, tag, w, 2, ok, 2);
}

static int open_camera(struct ctl_script *s, uint8_t dev, uint16_t *tag, int newer)
{
    const struct cap_kinect_calib *c = &cap_kinect_1414_calib;
    uint8_t pad[8] = { 0 }, shift[4] = { 0 }, reg[118] = { 0 }, fixed[FIXED_PARAMS_NEWER] = { 0 };
    for (int i = 0; i < 3; i++) avb_put_le16(pad + 2 + 2 * i, c->pad[i]);
    for (int i = 0; i < 29; i++) avb_put_le32(reg + 2 + 4 * i, (uint32_t)c->reg[i]);
    avb_put_le16(shift + 2, c->const_shift);
    for (int i = 0; i < 4; i++) {
        uint32_t bits;
        memcpy(&bits, &c->zero_plane[i], 4);
        avb_put_le32(fixed + ZERO_PLANE_OFFSET + 4 * i, bits);
    }
    /* Resolution and fps 0, as Debian's libfreenect 0.5.3 sends them at open time. */
    const uint16_t p41[5] = { 0x41, 0, 0, 0, 0 }, p04[5] = { 0 }, p40[5] = { 0x40, 0, 0, 0, 0 },
                   p00[5] = { 0x00, 0, 0, 0, 0 };
    int rc = command(s, dev, 0x16, tag, p41, 5, pad, sizeof pad);
    if (!rc) rc = command(s, dev, 0x04, tag, p04, 5, fixed, newer ? FIXED_PARAMS_NEWER : FIXED_PARAMS_1414);
    if (!rc) rc = command(s, dev, 0x16, tag, p40, 5, reg, sizeof reg);
    if (!rc) rc = command(s, dev, 0x16, tag, p00, 5, shift, sizeof shift);
    return rc;
}

/* reg <- value pairs of the stream starts (docs/reference/kinect-v1-protocol.md#start-and-stop-sequences). */
static const uint16_t depth_start_regs[][2] = {
    { 0x105, 0 }, { 0x06, 0 }, { 0x12, 3 }, { 0x13, 1 }, { 0x14, 0x1E }, { 0x06, 2 }, { 0x17, 0 } };
static const uint16_t video_start_regs[][2] = {
    { 0x0C, 0 }, { 0x0D, 1 }, { 0x0E, 0x1E }, { 0x05, 1 }, { 0x47, 0 } };

static int start_stream(struct ctl_script *s, uint8_t dev, uint16_t *tag, int stream)
{
    const uint16_t(*regs)[2] = stream == CAP_STREAM_DEPTH ? depth_start_regs : video_start_regs;
    unsigned n = stream == CAP_STREAM_DEPTH ? 7 : 5;
    uint16_t on_reg = stream == CAP_STREAM_DEPTH ? 0x06 : 0x05;
    if (!add_step(s, CTL_SUBMIT, (uint8_t)stream)) return -ENOSPC;
    for (unsigned i = 0; i < n; i++) {
        if (write_reg(s, dev, tag, regs[i][0], regs[i][1])) return -ENOSPC;
        if (regs[i][0] == on_reg && regs[i][1] != 0 && !add_step(s, CTL_FRAMES_ON, (uint8_t)stream))
            return -ENOSPC;
    }
    return 0;
}

int cap_ctl_build(struct ctl_script *s, const struct cap_synth_config *cfg)
{
    s->n = 0;
    s->used = 0;
    int k4w = cfg->model == CAP_MODEL_K4W, newer = cfg->model != CAP_MODEL_1414;
    const char *serial = cfg->serial ? cfg->serial : "A00366A08792039A";
    for (unsigned k = 0; k < cfg->n_kinects; k++) {
        char *ser = (char *)pool_take(s, 64);
        if (!ser) return -ENOSPC;
        snprintf(ser, 64, "%s", serial);
        size_t sl = strlen(ser);
        if (k && sl) ser[sl - 1] = (char)('0' + k); /* Kinect k: last character replaced by k */
        uint8_t base = (uint8_t)(3 * k);
        struct devinfo motor = { (uint8_t)(CAP_DEV_MOTOR + base), PID_MOTOR, BCD_1414, "Xbox NUI Motor", NULL, 0 };
        struct devinfo audio = { (uint8_t)(CAP_DEV_AUDIO + base), k4w ? PID_AUDIO_K4W : PID_AUDIO,
                                 newer ? BCD_OTHER : BCD_1414, "Xbox NUI Audio", newer ? ser : NULL, 1 };
        struct devinfo cam = { (uint8_t)(CAP_DEV_CAMERA + base), k4w ? PID_CAMERA_K4W : PID_CAMERA,
                               newer ? BCD_OTHER : BCD_1414, "Xbox NUI Camera",
                               newer ? "0000000000000000" : ser, 2 };
        int rc = newer ? 0 : enumerate(s, &motor, k4w);
        if (!rc) rc = enumerate(s, &audio, k4w);
        if (!rc) rc = enumerate(s, &cam, k4w);
        if (rc) return rc;
    }
    uint8_t cam = CAP_DEV_CAMERA;
    uint16_t tag = 0;
    if (open_camera(s, cam, &tag, newer)) return -ENOSPC;
    if (cfg->depth_frames && start_stream(s, cam, &tag, CAP_STREAM_DEPTH)) return -ENOSPC;
    if (cfg->video_frames && start_stream(s, cam, &tag, CAP_STREAM_VIDEO)) return -ENOSPC;
    if (!add_step(s, CTL_WAIT_DONE, 0)) return -ENOSPC;
    if (cfg->depth_frames) {
        if (write_reg(s, cam, &tag, 0x06, 0) || !add_step(s, CTL_CANCEL, CAP_STREAM_DEPTH)) return -ENOSPC;
    }
    if (cfg->video_frames) {
        if (write_reg(s, cam, &tag, 0x05, 0) || !add_step(s, CTL_CANCEL, CAP_STREAM_VIDEO)) return -ENOSPC;
    }
    return 0;
}
