/* SPDX-License-Identifier: Apache-2.0 */
/* usb_enum.c — enumeration-style descriptor reads over EP0 (usb_record_descriptors, see usb.h). */
#include <errno.h>

#include "core/bytes.h"
#include "core/log.h"
#include "usb/usb.h"

#define GET_DESCRIPTOR 0x06 /* USB 2.0 9.4.3 */
#define LANG_EN_US 0x0409

static int get_desc(struct usb_dev *dev, uint8_t type, uint8_t index, uint16_t lang, uint8_t *buf, uint16_t len)
{
    return usb_control(dev, 0x80, GET_DESCRIPTOR, (uint16_t)(type << 8 | index), lang, buf, len, 1000);
}

int usb_record_descriptors(struct usb_dev *dev)
{
    uint8_t buf[512];
    int r = get_desc(dev, 1, 0, 0, buf, 18); /* device */
    if (r < 18) {
        LOG_E("usb", "device descriptor: %s", r < 0 ? usb_strerror(r) : "short");
        return r < 0 ? r : -EPROTO;
    }
    uint8_t strings[3] = { buf[14], buf[15], buf[16] }; /* iManufacturer, iProduct, iSerialNumber */
    r = get_desc(dev, 2, 0, 0, buf, 9); /* configuration header */
    if (r < 9) return r < 0 ? r : -EPROTO;
    uint16_t total = avb_le16(buf + 2) /* wTotalLength */;
    if (total > sizeof buf) total = sizeof buf;
    r = get_desc(dev, 2, 0, 0, buf, total);
    if (r < 0) return r;
    r = get_desc(dev, 3, 0, 0, buf, 255); /* string 0: language ids */
    if (r < 0) return r;
    for (int i = 0; i < 3; i++)
        if (strings[i] && (r = get_desc(dev, 3, strings[i], LANG_EN_US, buf, 255)) < 0) return r;
    return 0;
}
