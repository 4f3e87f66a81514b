/* SPDX-License-Identifier: Apache-2.0 */
/* kin_reconnect.c — opening the same Kinect again after it left and came back (kinect.h,
 * kin_reconnect). Everything carved at kin_open (iso transfers and buffers, frame slots, rings,
 * registration tables) is reused: the old handles are closed, the device is looked up again by
 * serial, its camera (and motor/audio) opened and claimed, the open-time command sequence run, the
 * streams moved onto the new handle (usb_iso_rebind) and started. Nothing is allocated here; the
 * USB handles come from the backend's fixed table (usb.h). */
#include <errno.h>
#include <string.h>

#include "core/log.h"
#include "kinect/kin_priv.h"

static void drop_handles(struct kin_dev *dev)
{
    if (dev->motor) { if (!atomic_load(&dev->gone)) usb_release(dev->motor, 0); usb_close(dev->motor); dev->motor = NULL; }
    if (dev->audio) { if (!atomic_load(&dev->gone)) usb_release(dev->audio, 0); usb_close(dev->audio); dev->audio = NULL; }
    if (dev->cam) {
        if (!atomic_load(&dev->gone)) usb_release(dev->cam, KIN_CAM_IFACE);
        usb_close(dev->cam);
        dev->cam = NULL;
    }
}

/* The listed Kinect that is ours: the same serial (the same model when no serial was read). */
static int find_again(const struct kin_dev *dev, const struct kin_desc *list, int n)
{
    for (int i = 0; i < n; i++) {
        if (dev->desc.serial[0] ? !strcmp(list[i].serial, dev->desc.serial) : list[i].model == dev->desc.model) return i;
    }
    return -1;
}

int kin_reconnect(struct kin_dev *dev)
{
    static struct kin_desc list[KIN_MAX_DEVICES]; /* control thread only */
    for (int i = 0; i < 2; i++) { /* normally stopped already (kin_poll on the departure) */
        struct kin_strm *s = &dev->s[i];
        if (!s->mode) continue;
        atomic_store(&dev->gone, 1); /* no stop register writes: the old handle is dead */
        kin_cam_stop(dev, s);
        if (s->iso && usb_iso_in_flight(s->iso) && usb_iso_stop(s->iso, (int)dev->set.stop_timeout_ms)) {
            LOG_E("kinect", "%s: transfers of the lost device never came back; cannot reconnect", s->mode->name);
            return -EBUSY;
        }
    }
    drop_handles(dev);
    int n = kin_list(dev->usb, list, KIN_MAX_DEVICES);
    if (n < 0) return n;
    if (n > KIN_MAX_DEVICES) n = KIN_MAX_DEVICES;
    int pick = find_again(dev, list, n);
    if (pick < 0) return -ENODEV; /* not back (yet) */
    struct kin_desc was = dev->desc;
    dev->desc = list[pick];
    int r = usb_open(dev->usb, &dev->desc.camera, &dev->cam);
    if (r) {
        dev->cam = NULL;
        if (r == -EBUSY)
            LOG_E("kinect", "camera %03u/%03u: busy at open: another process holds the Kinect (a previous avatarbox after "
                  "an unclean exit?); find it with: fuser -v /dev/bus/usb/%03u/%03u; retrying", dev->desc.camera.bus,
                  dev->desc.camera.address, dev->desc.camera.bus, dev->desc.camera.address);
        return r;
    }
    atomic_store(&dev->gone, 0);
    atomic_store(&dev->failed, 0);
    if ((r = usb_detach_kernel(dev->cam, KIN_CAM_IFACE)) < 0) goto fail;
    dev->kernel_detached = r == 1;
    if ((r = kin_claim_camera(dev, 0)) != 0) goto fail; /* EBUSY: logged with the holder; the caller retries */
    if (dev->desc.model == KIN_MODEL_K4W && (r = usb_set_alt(dev->cam, KIN_CAM_IFACE, KIN_K4W_ALT)) != 0) goto fail;
    if (dev->set.open_motor) kin_open_siblings(dev);
    dev->cam_tag = 0;
    struct kin_calib before = dev->cal;
    if ((r = kin_cam_fetch_calib(dev)) != 0) goto fail;
    if (dev->cal_ok && memcmp(&before, &dev->cal, sizeof before))
        LOG_W("kinect", "the Kinect came back with another calibration than at open; the mm and registration tables "
              "of the first open are kept (restart to rebuild them)");
    for (int i = 0; i < 2; i++)
        if (dev->s[i].iso && (r = usb_iso_rebind(dev->s[i].iso, dev->cam)) != 0) goto fail;
    if ((r = kin_start_streams(dev)) != 0) goto fail;
    if (was.camera.address != dev->desc.camera.address || was.camera.bus != dev->desc.camera.bus)
        LOG_I("kinect", "camera now at bus %u address %u", dev->desc.camera.bus, dev->desc.camera.address);
    return 0;
fail:
    atomic_store(&dev->gone, 1);
    drop_handles(dev);
    return r;
}
