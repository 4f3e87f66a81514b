/* SPDX-License-Identifier: Apache-2.0 */
/* replay_devs.c — the device list of a replay: descriptors from the capture's GET_DESCRIPTOR
 * exchanges, or defaults inferred from the traffic, plus a root hub per bus (the parent) and, for a
 * model 1414 camera recorded without its motor, a synthesised motor (a real 1414 always has one), and
 * for each Kinect its internal hub, the parent of its camera, motor and audio (sibling matching). */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include "replay/replay.h"
#include "core/log.h"

/* Kinect ids: kinect/kin_wire.h (docs/reference/kinect-v1-protocol.md#usb-devices-and-models). */
#define VID_LINUX 0x1d6b     /* Linux Foundation root hubs */
#define BCD_MOTOR 0x0105     /* bcdDevice of a synthesised motor (plausible, not read from a device) */
#define BCD_AUDIO 0x0100     /* bcdDevice of a synthesised audio device (plausible) */

/* Configuration descriptors used when the capture has none (layout as docs/capture-format.md 3.1). */
static const uint8_t cfg_camera[] = {
    9, 2, 32, 0, 1, 1, 0, 0x80, 0xFA,
    9, 4, 0, 0, 2, 0xFF, 0xFF, 0xFF, 0,
    7, 5, 0x81, 1, 0xC0, 0x0B, 1, /* iso IN, 0x0BC0 = 960 bytes x 2 transactions = 1920 */
    7, 5, 0x82, 1, 0xC0, 0x0B, 1,
};
static const uint8_t cfg_motor[] = { 9, 2, 18, 0, 1, 1, 0, 0x80, 0xFA, 9, 4, 0, 0, 0, 0xFF, 0, 0, 0 };
static const uint8_t cfg_audio[] = {
    9, 2, 55, 0, 2, 1, 0, 0x80, 0xFA,
    9, 4, 0, 0, 2, 0xFF, 0, 0, 0,
    7, 5, 0x01, 2, 0x00, 0x02, 0, 7, 5, 0x81, 2, 0x00, 0x02, 0, /* bulk 512 */
    9, 4, 1, 0, 2, 0xFF, 0, 0, 0,
    7, 5, 0x82, 1, 0x0C, 0x02, 1, 7, 5, 0x02, 1, 0x4C, 0x00, 1, /* iso 524 IN, 76 OUT (audio blocks) */
};
static const uint8_t cfg_hub[] = {
    9, 2, 25, 0, 1, 1, 0, 0xE0, 0, 9, 4, 0, 0, 1, 9, 0, 0, 0, 7, 5, 0x81, 3, 4, 0, 12,
};
static const uint8_t cfg_other[] = { 9, 2, 18, 0, 1, 1, 0, 0x80, 0x32, 9, 4, 0, 0, 0, 0xFF, 0, 0, 0 };

int rp_parse_config(struct libusb_device *d)
{
    const uint8_t *p = d->raw_config;
    uint32_t n = d->raw_config_len, o = 0;
    struct libusb_config_descriptor *c = &d->cfg;
    memset(c, 0, sizeof *c);
    memset(d->ifs, 0, sizeof d->ifs);
    if (n < LIBUSB_DT_CONFIG_SIZE || p[1] != LIBUSB_DT_CONFIG) return -EINVAL;
    c->bLength = p[0]; c->bDescriptorType = p[1]; c->wTotalLength = avb_le16(p + 2);
    c->bNumInterfaces = p[4]; c->bConfigurationValue = p[5]; c->iConfiguration = p[6];
    c->bmAttributes = p[7]; c->MaxPower = p[8];
    c->interface = d->ifs;
    struct libusb_interface_descriptor *cur = NULL;
    int ifn = -1;
    for (o = p[0]; o + 2 <= n && p[o] >= 2 && o + p[o] <= n; o += p[o]) {
        const uint8_t *q = p + o;
        if (q[1] == LIBUSB_DT_INTERFACE && q[0] >= LIBUSB_DT_INTERFACE_SIZE) {
            int i = q[2], a = q[3];
            cur = NULL;
            if (i >= RP_MAX_IFACES || a >= RP_MAX_ALTS) continue;
            cur = &d->alts[i][a];
            memset(cur, 0, sizeof *cur);
            cur->bLength = q[0]; cur->bDescriptorType = q[1]; cur->bInterfaceNumber = q[2];
            cur->bAlternateSetting = q[3]; cur->bNumEndpoints = 0; cur->bInterfaceClass = q[5];
            cur->bInterfaceSubClass = q[6]; cur->bInterfaceProtocol = q[7]; cur->iInterface = q[8];
            cur->endpoint = d->eps[i][a];
            d->ifs[i].altsetting = d->alts[i];
            if (d->ifs[i].num_altsetting < a + 1) d->ifs[i].num_altsetting = a + 1;
            if (i > ifn) ifn = i;
        } else if (q[1] == LIBUSB_DT_ENDPOINT && q[0] >= LIBUSB_DT_ENDPOINT_SIZE && cur &&
                   cur->bNumEndpoints < RP_MAX_EPS) {
            struct libusb_endpoint_descriptor *e =
                &d->eps[cur->bInterfaceNumber][cur->bAlternateSetting][cur->bNumEndpoints++];
            memset(e, 0, sizeof *e);
            e->bLength = q[0]; e->bDescriptorType = q[1]; e->bEndpointAddress = q[2];
            e->bmAttributes = q[3]; e->wMaxPacketSize = avb_le16(q + 4); e->bInterval = q[6];
        }
    }
    if (ifn + 1 < c->bNumInterfaces) c->bNumInterfaces = (uint8_t)(ifn + 1);
    return 0;
}

static void set_desc(struct libusb_device *d, uint16_t vid, uint16_t pid, uint16_t bcd, uint8_t cls,
                     const char *product, int serial)
{
    struct libusb_device_descriptor *dd = &d->desc;
    *dd = (struct libusb_device_descriptor){ LIBUSB_DT_DEVICE_SIZE, LIBUSB_DT_DEVICE, 0x0200, cls, 0, 0,
                                             64, vid, pid, bcd, 1, 2, (uint8_t)(serial ? 3 : 0), 1 };
    snprintf(d->str[1], RP_MAX_STRLEN, "%s", vid == KIN_VID ? "Microsoft" : "Linux Foundation");
    snprintf(d->str[2], RP_MAX_STRLEN, "%s", product);
    if (serial) snprintf(d->str[3], RP_MAX_STRLEN, "RPLY%04X%08X", d->bus, d->addr); /* 16 chars */
}

static void set_config(struct libusb_device *d, const uint8_t *cfg, size_t n)
{
    memcpy(d->raw_config, cfg, n);
    d->raw_config_len = (uint16_t)n;
}

static int has_vendor_req(const struct libusb_device *d, uint8_t req)
{
    for (uint32_t i = 0; i < d->n_ctl; i++)
        if (d->ctl[i].xfer_type == USB_XFER_CONTROL && (d->ctl[i].setup[0] & 0x60) == 0x40 && d->ctl[i].setup[1] == req) return 1;
    return 0;
}

static int has_bulk(const struct libusb_device *d)
{
    for (uint32_t i = 0; i < d->n_ctl; i++) if (d->ctl[i].xfer_type == USB_XFER_BULK) return 1;
    return 0;
}

static void infer(struct libusb_device *d)
{
    if (d->have_desc) {
        uint16_t v = d->desc.idVendor, p = d->desc.idProduct;
        if (d->desc.bDeviceClass == LIBUSB_CLASS_HUB) d->kind = RP_KIND_HUB;
        else if (v == KIN_VID && (p == KIN_PID_CAMERA || p == KIN_PID_CAMERA_K4W)) d->kind = RP_KIND_CAMERA;
        else if (v == KIN_VID && p == KIN_PID_MOTOR) d->kind = RP_KIND_MOTOR;
        else if (v == KIN_VID && (p == KIN_PID_AUDIO || p == KIN_PID_AUDIO_K4W_BOOT || p == KIN_PID_AUDIO_K4W ||
                                  p == KIN_PID_AUDIO_K4W_BETA))
            d->kind = RP_KIND_AUDIO;
        else d->kind = RP_KIND_OTHER;
    } else {
        if (d->n_streams || d->n_gm) d->kind = RP_KIND_CAMERA;
        else if (has_vendor_req(d, KIN_MOTOR_SET_TILT) || has_vendor_req(d, KIN_MOTOR_GET_STATE) ||
                 has_vendor_req(d, KIN_MOTOR_SET_LED))
            d->kind = RP_KIND_MOTOR;
        else if (has_bulk(d)) d->kind = RP_KIND_AUDIO;
        else d->kind = RP_KIND_OTHER;
        if (d->kind == RP_KIND_CAMERA) set_desc(d, KIN_VID, KIN_PID_CAMERA, KIN_BCD_1414, 0, "Xbox NUI Camera", 1);
        else if (d->kind == RP_KIND_MOTOR) set_desc(d, KIN_VID, KIN_PID_MOTOR, BCD_MOTOR, 0, "Xbox NUI Motor", 0);
        else if (d->kind == RP_KIND_AUDIO) set_desc(d, KIN_VID, KIN_PID_AUDIO, BCD_AUDIO, 0, "Xbox NUI Audio", 1);
        else set_desc(d, 0, 0, 0, 0, "unknown", 0);
        d->have_desc = 1;
    }
    if (d->raw_config_len == 0) {
        switch (d->kind) {
        case RP_KIND_CAMERA: set_config(d, cfg_camera, sizeof cfg_camera); break;
        case RP_KIND_MOTOR: set_config(d, cfg_motor, sizeof cfg_motor); break;
        case RP_KIND_AUDIO: set_config(d, cfg_audio, sizeof cfg_audio); break;
        case RP_KIND_HUB: set_config(d, cfg_hub, sizeof cfg_hub); break;
        default: set_config(d, cfg_other, sizeof cfg_other); break;
        }
    }
}

static int addr_used(uint16_t bus, int addr)
{
    for (int i = 0; i < rp.n_devs; i++) if (rp.devs[i].bus == bus && rp.devs[i].addr == addr) return 1;
    return 0;
}

static struct libusb_device *add_synth(uint16_t bus, int prefer)
{
    int addr = prefer;
    if (addr < 2 || addr > 127 || addr_used(bus, addr))
        for (addr = 2; addr <= 127 && addr_used(bus, addr); addr++) {}
    if (addr > 127 || rp.n_devs >= RP_MAX_DEVS) return NULL;
    struct libusb_device *d = &rp.devs[rp.n_devs];
    memset(d, 0, sizeof *d);
    d->idx = rp.n_devs++;
    d->bus = bus;
    d->addr = (uint8_t)addr;
    d->synthetic = 1;
    return d;
}

int rp_finalize_devices(void)
{
    int n_rec = rp.n_devs;
    for (int i = 0; i < n_rec; i++) infer(&rp.devs[i]);
    for (int i = 0; i < n_rec; i++) { /* a 1414 camera without a recorded motor gets one */
        struct libusb_device *c = &rp.devs[i];
        if (c->kind != RP_KIND_CAMERA || c->desc.idProduct != KIN_PID_CAMERA || c->desc.bcdDevice != KIN_BCD_1414) continue;
        int found = 0;
        for (int k = 0; k < rp.n_devs; k++) found |= rp.devs[k].bus == c->bus && rp.devs[k].kind == RP_KIND_MOTOR;
        if (found) continue;
        struct libusb_device *m = add_synth(c->bus, c->addr - 2);
        if (!m) break;
        m->kind = RP_KIND_MOTOR;
        set_desc(m, KIN_VID, KIN_PID_MOTOR, BCD_MOTOR, 0, "Xbox NUI Motor", 0);
        set_config(m, cfg_motor, sizeof cfg_motor);
        m->have_desc = 1;
    }
    int n_now = rp.n_devs;
    for (int i = 0; i < n_now; i++) { /* one root hub per bus */
        uint16_t bus = rp.devs[i].bus;
        int have = 0;
        for (int k = 0; k < rp.n_devs; k++) have |= rp.devs[k].bus == bus && rp.devs[k].kind == RP_KIND_HUB;
        if (have) continue;
        struct libusb_device *h = add_synth(bus, 1);
        if (!h) break;
        if (!addr_used(bus, 1)) h->addr = 1;
        h->kind = RP_KIND_HUB;
        set_desc(h, VID_LINUX, 0x0002, 0x0601, LIBUSB_CLASS_HUB, "EHCI Host Controller", 0);
        set_config(h, cfg_hub, sizeof cfg_hub);
        h->have_desc = 1;
    }
    /* Kinect hubs: the camera, motor and audio of one Kinect sit behind its internal hub. Recorded
     * devices are grouped in address order (each Kinect enumerates in turn): a kind seen twice
     * starts the next Kinect. Other devices hang from the root hub. */
    int n_before = rp.n_devs;
    for (int r = 0; r < n_before; r++) {
        struct libusb_device *root = &rp.devs[r], *grp = NULL;
        if (root->kind != RP_KIND_HUB) continue;
        root->parent = NULL;
        unsigned mask = 0;
        for (int a = 1; a < 128; a++)
            for (int i = 0; i < n_before; i++) {
                struct libusb_device *d = &rp.devs[i];
                if (d->bus != root->bus || d->addr != a || d == root) continue;
                d->parent = root;
                if (d->kind != RP_KIND_CAMERA && d->kind != RP_KIND_MOTOR && d->kind != RP_KIND_AUDIO) continue;
                if (!grp || (mask & (1u << d->kind))) {
                    struct libusb_device *h = add_synth(d->bus, 2);
                    if (!h) break;
                    h->kind = RP_KIND_HUB;
                    h->parent = root;
                    set_desc(h, 0x0409, 0x005a, 0x0100, LIBUSB_CLASS_HUB, "Kinect hub", 0); /* NEC hub in lsusb of a Kinect */
                    snprintf(h->str[1], RP_MAX_STRLEN, "NEC");
                    set_config(h, cfg_hub, sizeof cfg_hub);
                    h->have_desc = 1;
                    grp = h;
                    mask = 0;
                }
                mask |= 1u << d->kind;
                d->parent = grp;
            }
    }
    for (int i = 0; i < rp.n_devs; i++) {
        struct libusb_device *d = &rp.devs[i];
        uint8_t port = 1;
        for (int k = 0; k < rp.n_devs; k++)
            if (k != i && d->parent && rp.devs[k].parent == d->parent && rp.devs[k].addr < d->addr) port++;
        d->port = d->parent ? port : 0;
        if (rp_parse_config(d) < 0) {
            LOG_E("replay", "%s: bus %u device %u: unreadable configuration descriptor", rp.path, d->bus, d->addr);
            return -EINVAL;
        }
        d->tilt_half_deg = 0;
    }
    /* listed in bus/address order, as libusb lists sysfs */
    int n = 0;
    for (int bus = 0; bus < 65536 && n < rp.n_devs; bus++) {
        int any = 0;
        for (int i = 0; i < rp.n_devs; i++) any |= rp.devs[i].bus == bus;
        if (!any) continue;
        for (int a = 0; a < 256; a++)
            for (int i = 0; i < rp.n_devs; i++)
                if (rp.devs[i].bus == bus && rp.devs[i].addr == a) rp.list[n++] = &rp.devs[i];
    }
    rp.list[n] = NULL;
    for (int i = 0; i < rp.n_devs; i++)
        LOG_D("replay", "%s: bus %u addr %u %04x:%04x bcd %04x serial '%s'%s", rp.path, rp.devs[i].bus,
              rp.devs[i].addr, rp.devs[i].desc.idVendor, rp.devs[i].desc.idProduct, rp.devs[i].desc.bcdDevice,
              rp.devs[i].desc.iSerialNumber < RP_MAX_STRINGS ? rp.devs[i].str[rp.devs[i].desc.iSerialNumber] : "",
              rp.devs[i].synthetic ? " (synthesised)" : "");
    return 0;
}
