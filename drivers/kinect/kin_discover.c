/* SPDX-License-Identifier: Apache-2.0 */
/* kin_discover.c — models, sibling matching and serial numbers
 * (docs/reference/kinect-v1-protocol.md#usb-devices-and-models, #libusb-calls-of-libfreenect). */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "core/log.h"
#include "kinect/kinect.h"

const char *kin_model_name(enum kin_model m)
{
    switch (m) {
    case KIN_MODEL_1414: return "Kinect 1414";
    case KIN_MODEL_1473: return "Kinect 1473";
    case KIN_MODEL_K4W: return "Kinect for Windows 1517";
    }
    return "unknown";
}

static int is_camera(const struct usb_dev_info *d)
{
    return d->vid == KIN_VID && (d->pid == KIN_PID_CAMERA || d->pid == KIN_PID_CAMERA_K4W);
}

static int is_audio_for(const struct usb_dev_info *d, enum kin_model m)
{
    if (d->vid != KIN_VID) return 0;
    if (m == KIN_MODEL_K4W)
        return d->pid == KIN_PID_AUDIO_K4W_BOOT || d->pid == KIN_PID_AUDIO_K4W || d->pid == KIN_PID_AUDIO_K4W_BETA;
    return d->pid == KIN_PID_AUDIO;
}

static int is_motor(const struct usb_dev_info *d, enum kin_model m)
{
    return m == KIN_MODEL_1414 && d->vid == KIN_VID && d->pid == KIN_PID_MOTOR;
}

/* libfreenect's fnusb_find_sibling_device order: same bus and parent; else the only one on the
 * bus; else the only one on the system. Returns the index or -1. */
static int find_sibling(const struct usb_dev_info *devs, int n, const struct usb_dev_info *cam, enum kin_model m,
                        int (*kind)(const struct usb_dev_info *, enum kin_model))
{
    int on_bus = -1, n_bus = 0, any = -1, n_any = 0;
    for (int i = 0; i < n; i++) {
        const struct usb_dev_info *d = &devs[i];
        if (!kind(d, m)) continue;
        if (d->bus == cam->bus && cam->parent_id && d->parent_id == cam->parent_id) return i;
        if (d->bus == cam->bus) { on_bus = i; n_bus++; }
        any = i;
        n_any++;
    }
    if (n_bus == 1) return on_bus;
    if (n_bus == 0 && n_any == 1) return any;
    return -1;
}

int kin_list_from(const struct usb_dev_info *devs, int n, struct kin_desc *out, int max)
{
    int k = 0;
    for (int i = 0; i < n; i++) {
        if (!is_camera(&devs[i])) continue;
        if (k < max) {
            struct kin_desc *d = &out[k];
            memset(d, 0, sizeof *d);
            d->camera = devs[i];
            d->model = devs[i].pid == KIN_PID_CAMERA_K4W ? KIN_MODEL_K4W
                       : devs[i].bcd_device == KIN_BCD_1414 ? KIN_MODEL_1414 : KIN_MODEL_1473;
            int mi = find_sibling(devs, n, &devs[i], d->model, is_motor);
            int ai = find_sibling(devs, n, &devs[i], d->model, is_audio_for);
            if (mi >= 0) { d->motor = devs[mi]; d->has_motor = 1; }
            if (ai >= 0) {
                d->audio = devs[ai];
                d->has_audio = 1;
                d->audio_fw_running = devs[ai].num_interfaces >= KIN_AUDIO_FW_IFACES && devs[ai].pid != KIN_PID_AUDIO_K4W_BOOT;
            }
        }
        k++;
    }
    return k;
}

static void read_serial(struct usb_ctx *usb, const struct usb_dev_info *info, char *buf, size_t len)
{
    struct usb_dev *h;
    buf[0] = 0;
    if (!info->i_serial || usb_open(usb, info, &h)) return;
    if (usb_get_string(h, info->i_serial, buf, len) < 0) buf[0] = 0;
    usb_close(h);
}

int kin_list(struct usb_ctx *usb, struct kin_desc *out, int max)
{
    static struct usb_dev_info devs[USB_MAX_DEVS]; /* control thread only; too big for a small stack */
    int n = usb_list(usb, devs, USB_MAX_DEVS);
    if (n < 0) return n;
    if (n > USB_MAX_DEVS) n = USB_MAX_DEVS;
    int k = kin_list_from(devs, n, out, max);
    for (int i = 0; i < k && i < max; i++) {
        struct kin_desc *d = &out[i];
        if (d->model == KIN_MODEL_1414) {
            read_serial(usb, &d->camera, d->serial, sizeof d->serial);
        } else if (d->has_audio) {
            /* 1473/K4W cameras report 0000000000000000; the audio device carries the real one */
            read_serial(usb, &d->audio, d->serial, sizeof d->serial);
        } else {
            read_serial(usb, &d->camera, d->serial, sizeof d->serial);
        }
        LOG_D("kinect", "found %s serial '%s' on bus %u addr %u (motor %d, audio %d, audio fw %d)",
              kin_model_name(d->model), d->serial, d->camera.bus, d->camera.address, d->has_motor, d->has_audio,
              d->audio_fw_running);
    }
    return k;
}
