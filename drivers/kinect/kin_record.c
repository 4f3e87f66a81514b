/* SPDX-License-Identifier: Apache-2.0 */
/* kin_record.c — helpers for recording through the USB tap (`avatarbox record`). Kept in
 * its own file so that programs not recording do not pull usb_record_descriptors in. */
#include "core/log.h"
#include "kinect/kin_priv.h"

int kin_record_enumeration(struct kin_dev *dev)
{
    struct usb_dev *h[3] = { dev->motor, dev->audio, dev->cam }; /* the synthesiser's order */
    for (int i = 0; i < 3; i++) {
        if (!h[i]) continue;
        int r = usb_record_descriptors(h[i]);
        if (r) { LOG_E("kinect", "recording descriptors: %s", usb_strerror(r)); return r; }
    }
    return 0;
}
