/* SPDX-License-Identifier: Apache-2.0 */
/* out_cfg.c — schema of [serial], [gpio] and [udp] (out_cfg.h). */
#include "out/out_cfg.h"
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include "core/log.h"
#include "out/serial.h"

#define SS struct out_serial_settings
const struct avb_cfg_key out_serial_cfg_keys[] = {
    AVB_CFG_STRING(SS, port, "", "display controller line (e.g. /dev/ttyUSB0, /dev/ttyACM0); board = the board's UART; empty = no serial output"),
    AVB_CFG_INT(SS, baud, 1200, 4000000, "921600", "line rate, 8N1 (a termios rate: 115200, 230400, 460800, 921600, ...); the frames must fit it (docs/protocol.md)"),
    AVB_CFG_BOOL(SS, arkit, "false", "also send the 52 ARKit weights of every face (needs about 4x the bandwidth: 921600 baud for 4 faces)"),
    AVB_CFG_BOOL(SS, rtscts, "false", "RTS/CTS hardware flow control"),
    AVB_CFG_INT(SS, fps, 1, 120, "30", "frames per second the line budget is checked at (the Kinect's video rate)"),
    { 0 },
};
#undef SS

int out_serial_cfg_validate(const void *p, const char *file)
{
    const struct out_serial_settings *s = p;
    if (!ser_speed(s->baud)) {
        LOG_E("config", "%s: [serial] baud = %d is not a termios rate (1200 ... 115200, 230400, 460800, 500000, "
              "576000, 921600, 1000000, ... 4000000)", file, s->baud);
        return -EINVAL;
    }
    return 0;
}

#define GS struct out_gpio_settings
const struct avb_cfg_key out_gpio_cfg_keys[] = {
    AVB_CFG_STRING(GS, chip, "board", "GPIO chip, found by its label (gpiodetect); board = the board's (board.h; none on linux-pc); empty = no GPIO; fake = in-memory lines (tests)"),
    AVB_CFG_STRING(GS, face_line, "board", "line name of the face-present output (high while a face is tracked); board = board.h"),
    AVB_CFG_STRING(GS, strobe_line, "board", "line name of the frame strobe (one pulse per processed video frame); board = board.h"),
    AVB_CFG_STRING(GS, heartbeat_line, "board", "line name of the heartbeat (1 Hz square wave when healthy, 5 Hz on a fault, still when hung); board = board.h"),
    AVB_CFG_INT(GS, strobe_us, 1000, 20000, "1000", "frame strobe pulse width in microseconds"),
    { 0 },
};
#undef GS

#define US struct out_udp_settings
const struct avb_cfg_key out_udp_cfg_keys[] = {
    AVB_CFG_STRING(US, vmc, "", "VMC (OSC over UDP) receiver HOST[:PORT], default port 39539 (VSeeFace, VMagicMirror, Warudo, VNyan); empty = off"),
    AVB_CFG_STRING(US, ifm, "", "iFacialMocap UDP text receiver HOST[:PORT], default port 49983; empty = off"),
    { 0 },
};
#undef US

static int check_hostport(const char *v, const char *key, const char *file)
{
    if (!v[0]) return 0;
    const char *c = strrchr(v, ':');
    if (c && c != v && strchr(v, ':') == c) {
        char *end;
        long port = strtol(c + 1, &end, 10);
        if (*end || port < 1 || port > 65535) {
            LOG_E("config", "%s: [udp] %s = %s: the port must be 1..65535", file, key, v);
            return -EINVAL;
        }
    } else if (c == v) {
        LOG_E("config", "%s: [udp] %s = %s: expected HOST[:PORT]", file, key, v);
        return -EINVAL;
    }
    return 0;
}

int out_udp_cfg_validate(const void *p, const char *file)
{
    const struct out_udp_settings *s = p;
    int a = check_hostport(s->vmc, "vmc", file), b = check_hostport(s->ifm, "ifm", file);
    return a ? a : b;
}
