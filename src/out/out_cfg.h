/* SPDX-License-Identifier: Apache-2.0 */
/* out_cfg.h — the [serial], [gpio] and [udp] sections of config/avatarbox.conf: the outputs. */
#ifndef AVB_OUT_CFG_H
#define AVB_OUT_CFG_H
#include <stdbool.h>
#include "core/config.h"

#define OUT_PATH_MAX 200
#define OUT_NAME_MAX 48
#define OUT_VMC_PORT 39539   /* VMC Marionette default port (VirtualMotionCaptureProtocol) */
#define OUT_IFM_PORT 49983   /* iFacialMocap's UDP port */

/* [serial] */
struct out_serial_settings {
    char port[OUT_PATH_MAX];   /* "" = off; "board" = the board's UART (board.h) */
    int baud;
    bool arkit;                /* also send the 52 ARKit weights per face */
    bool rtscts;
    int fps;                   /* frame rate the line budget is checked at */
};
/* [gpio] */
struct out_gpio_settings {
    char chip[OUT_NAME_MAX];   /* chip label; "board" = board.h; "" = off; "fake" = in-memory (tests) */
    char face_line[OUT_NAME_MAX], strobe_line[OUT_NAME_MAX], heartbeat_line[OUT_NAME_MAX]; /* "board" */
    int strobe_us;
};
/* [udp] */
struct out_udp_settings {
    char vmc[OUT_PATH_MAX];    /* "HOST[:PORT]" of a VMC receiver; "" = off */
    char ifm[OUT_PATH_MAX];    /* "HOST[:PORT]" of an iFacialMocap receiver; "" = off */
};

extern const struct avb_cfg_key out_serial_cfg_keys[];
extern const struct avb_cfg_key out_gpio_cfg_keys[];
extern const struct avb_cfg_key out_udp_cfg_keys[];
int out_serial_cfg_validate(const void *serial_settings, const char *file);
int out_udp_cfg_validate(const void *udp_settings, const char *file);
#endif
