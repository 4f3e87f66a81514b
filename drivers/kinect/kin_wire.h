/* SPDX-License-Identifier: Apache-2.0 */
/* kin_wire.h — the Kinect v1 wire facts in one place: USB ids, endpoints, the 'GM'/'RB' command
 * channel (framing, opcodes, parameter ids, reply sizes), camera registers and their values, the
 * 12-byte isochronous packet header, packet geometry, and the motor/LED/accelerometer requests of
 * the 1414 motor device and of the 1473/K4W audio device.
 *
 * Facts, sources and the reasoning behind each number: docs/reference/kinect-v1-protocol.md (the
 * section is named next to each group). Constants only plus small inline header codecs: no state,
 * no allocation, any thread. Users: the driver (drivers/kinect) and the replay shim
 * (drivers/replay). The capture synthesiser (drivers/capture/cap_synth*.c) keeps its own copy on
 * purpose, as an independent oracle for the tests.
 *
 * Byte order: every multi-byte field is little-endian except the iso packet length (bytes 6-7,
 * big-endian) and the 1414 accelerometer values (big-endian int16); read and write them with
 * core/bytes.h. Worked example, the first packet of a depth frame, sequence 7, timestamp
 * 0x10000000: 52 42 00 71 00 07 06 E0 00 00 00 10 = 'R' 'B', pad, flag 0x71 (depth | start), pad,
 * seq 7, length 0x06E0 = 1760 (BE), timestamp (LE). */
#ifndef AVB_KIN_WIRE_H
#define AVB_KIN_WIRE_H
#include <stdint.h>
#include "core/bytes.h"

/* ---- USB devices (kinect-v1-protocol.md#usb-devices-and-models) ---- */
#define KIN_VID 0x045e                 /* Microsoft */
#define KIN_PID_CAMERA 0x02ae          /* camera of the 1414 and the 1473 */
#define KIN_PID_CAMERA_K4W 0x02bf      /* camera of the Kinect for Windows (model 1517) */
#define KIN_PID_MOTOR 0x02b0           /* motor/LED/accelerometer device, 1414 only */
#define KIN_PID_AUDIO 0x02ad           /* audio device of the 1414 and the 1473 */
#define KIN_PID_AUDIO_K4W_BOOT 0x02be  /* K4W audio device in its bootloader state */
#define KIN_PID_AUDIO_K4W 0x02c3       /* K4W audio device running the final-SDK firmware */
#define KIN_PID_AUDIO_K4W_BETA 0x02bb  /* K4W audio device running the beta-SDK firmware */
#define KIN_BCD_1414 0x010B            /* bcdDevice of a 1414 camera; any other 02ae is a 1473 */
#define KIN_AUDIO_FW_IFACES 2          /* the audio device shows >= 2 interfaces once its firmware runs */
#define KIN_CAM_IFACE 0                /* the camera's only (vendor) interface */
#define KIN_K4W_ALT 1                  /* K4W: the iso endpoints exist in alternate setting 1 only */

/* ---- endpoints (kinect-v1-protocol.md#isochronous-streams) ---- */
#define KIN_EP_VIDEO 0x81              /* camera iso IN: Bayer, UYVY or IR */
#define KIN_EP_DEPTH 0x82              /* camera iso IN: depth */
#define KIN_EP_AUDIO_BULK_OUT 0x01     /* audio interface 0 bulk OUT: 1473/K4W motor commands */
#define KIN_EP_AUDIO_BULK_IN 0x81      /* audio interface 0 bulk IN: their replies */
#define KIN_ISO_WMAXPACKET 0x0BC0      /* wMaxPacketSize: 960 bytes x (1 + 1) transactions per microframe */
#define KIN_ISO_SLOT_BYTES 1920u       /* max iso packet size = buffer stride per packet when the endpoint cannot say */

/* ---- command channel, EP0 (kinect-v1-protocol.md#camera-commands) ---- */
#define KIN_CMD_RT_OUT 0x40            /* bmRequestType: vendor, device, host to device */
#define KIN_CMD_RT_IN 0xC0             /* bmRequestType: vendor, device, device to host */
#define KIN_CMD_REQ 0                  /* bRequest (wValue and wIndex are 0 too) */
#define KIN_CMD_MAGIC0 'G'             /* command magic "GM", host to device */
#define KIN_CMD_MAGIC1 'M'
#define KIN_RPL_MAGIC0 'R'             /* reply magic "RB", device to host (also the iso packet magic) */
#define KIN_RPL_MAGIC1 'B'
#define KIN_CMD_OFF_MAGIC 0            /* header: 2 bytes magic */
#define KIN_CMD_OFF_LEN 2              /* header: u16 LE payload length in 16-bit words */
#define KIN_CMD_OFF_CMD 4              /* header: u16 LE opcode (the reply echoes it) */
#define KIN_CMD_OFF_TAG 6              /* header: u16 LE tag (the reply echoes it) */
#define KIN_CMD_HDR_BYTES 8            /* header size; the payload follows */
#define KIN_CMD_OUT_MAX 0x400          /* header + payload limit of a command */
#define KIN_CMD_RPL_WLENGTH 0x200      /* wLength of every reply read; a read of exactly this many bytes is xHCI junk */

/* Command opcodes (header bytes 4-5). */
#define KIN_OP_READ_REG 0x02           /* payload reg; reply 4 bytes: u16 ?, u16 value */
#define KIN_OP_WRITE_REG 0x03          /* payload reg, value; reply 2 bytes: u16 status, 0 = ok */
#define KIN_OP_FIXED_PARAMS 0x04       /* payload 5 x u16 0; reply 322 (1414) or 334 bytes */
#define KIN_OP_ALGO_PARAMS 0x16        /* payload param id, format 0, resolution, fps, offset 0 */
#define KIN_OP_CMOS 0x95               /* payload count 1, reg (| KIN_CMOS_WRITE), value; reply 6 bytes */
#define KIN_RPL_READ_REG 4
#define KIN_RPL_WRITE_REG 2
#define KIN_RPL_CMOS 6
#define KIN_CMOS_WRITE 0x8000          /* bit 15 of the CMOS register word: write (clear: read) */

/* cmd 0x16 parameter ids and their reply payload sizes (each reply starts with a 2-byte prefix). */
#define KIN_ALGO_CONST_SHIFT 0x00      /* reply 4 bytes: prefix, u16 const_shift */
#define KIN_ALGO_REGISTRATION 0x40     /* reply 118 bytes: prefix, 29 x int32 LE registration params */
#define KIN_ALGO_PAD_INFO 0x41         /* reply 8 bytes: prefix, u16 start_lines, end_lines, cropping_lines */
#define KIN_RPL_CONST_SHIFT 4
#define KIN_RPL_REGISTRATION 118
#define KIN_RPL_PAD_INFO 8
#define KIN_ALGO_PREFIX 2              /* bytes before the first value of a cmd 0x16 reply */
#define KIN_ALGO_RES_640 1             /* resolution word: 640x480 */
#define KIN_ALGO_WORDS 5               /* u16 words of a cmd 0x16 / 0x04 request */
#define KIN_FIXED_PARAMS_1414 322      /* cmd 0x04 reply payload of a 1414 */
#define KIN_FIXED_PARAMS_NEWER 334     /* cmd 0x04 reply payload of a 1473 or K4W */
#define KIN_FIXED_ZERO_PLANE 94        /* 4 LE floats there: emitter dist, rcmos dist, ZPD, ZPPS */

/* ---- camera registers (kinect-v1-protocol.md#camera-registers, #start-and-stop-sequences) ---- */
#define KIN_REG_VIDEO_CTL 0x05         /* video endpoint stream: KIN_VIDEO_CTL_* */
#define KIN_REG_DEPTH_CTL 0x06         /* depth stream: KIN_DEPTH_CTL_* */
#define KIN_REG_COLOUR_FMT 0x0C        /* KIN_COLOUR_FMT_* */
#define KIN_REG_COLOUR_RES 0x0D        /* KIN_RES_* */
#define KIN_REG_COLOUR_FPS 0x0E        /* frames per second */
#define KIN_REG_DEPTH_FMT 0x12         /* KIN_DEPTH_FMT_* */
#define KIN_REG_DEPTH_RES 0x13         /* KIN_RES_* */
#define KIN_REG_DEPTH_FPS 0x14         /* frames per second */
#define KIN_REG_IR_BRIGHTNESS 0x15     /* projector brightness 1..50 */
#define KIN_REG_DEPTH_MIRROR 0x17      /* 0 = no horizontal flip */
#define KIN_REG_IR_FMT 0x19            /* 0 = 10-bit packed */
#define KIN_REG_IR_RES 0x1A            /* KIN_RES_* (640 means 640x488 for IR) */
#define KIN_REG_IR_FPS 0x1B            /* frames per second */
#define KIN_REG_COLOUR_MIRROR 0x47     /* 0 = no horizontal flip */
#define KIN_REG_IR_MIRROR 0x48         /* 0 = no horizontal flip */
#define KIN_REG_PROJ_CYCLE 0x105       /* projector auto-cycle, written 0 before streaming */

#define KIN_VIDEO_CTL_STOP 0
#define KIN_VIDEO_CTL_COLOUR 1         /* Bayer or UYVY on the video endpoint */
#define KIN_VIDEO_CTL_IR 3             /* IR on the video endpoint */
#define KIN_DEPTH_CTL_STOP 0
#define KIN_DEPTH_CTL_START 2
#define KIN_COLOUR_FMT_BAYER 0
#define KIN_COLOUR_FMT_UYVY 5
#define KIN_DEPTH_FMT_10BIT 2          /* 10-bit packed */
#define KIN_DEPTH_FMT_11BIT 3          /* 11-bit packed */
#define KIN_IR_FMT_10BIT 0             /* 10-bit packed */
#define KIN_RES_640 1                  /* 640x480 (IR: 640x488) */
#define KIN_RES_1280 2                 /* 1280x1024 */
#define KIN_FPS_30 0x1E
#define KIN_FPS_15 0x0F                /* also what 1280x1024 asks for (delivered at about 10 fps) */
#define KIN_OFF 0                      /* value of a mirror or auto-cycle register: off */

/* ---- isochronous packet header, 12 bytes (kinect-v1-protocol.md#iso-packet-header) ---- */
#define KIN_PKT_OFF_MAGIC 0            /* 'R' 'B' */
#define KIN_PKT_OFF_FLAG 3             /* stream nibble << 4 | position (byte 2 is padding) */
#define KIN_PKT_OFF_SEQ 5              /* u8 sequence, +1 per data packet of the stream, wraps (byte 4: unknown) */
#define KIN_PKT_OFF_LEN 6              /* u16 BIG-endian total packet length, header included */
#define KIN_PKT_OFF_TS 8               /* u32 LE timestamp of the ~60 MHz device clock */
#define KIN_PKT_HDR_BYTES 12
#define KIN_PKT_STREAM_DEPTH 0x70      /* flag high nibble of depth packets */
#define KIN_PKT_STREAM_VIDEO 0x80      /* flag high nibble of video packets */
#define KIN_PKT_STREAM_MASK 0xF0
#define KIN_PKT_POS_MASK 0x0F
#define KIN_PKT_POS_SOF 1              /* first packet of a frame: flags 0x71 / 0x81 */
#define KIN_PKT_POS_MID 2              /* middle packets: 0x72 / 0x82 */
#define KIN_PKT_POS_EOF 5              /* last packet: 0x75 / 0x85 */
#define KIN_MAX_LOST_RUN 5             /* libfreenect resyncs when more packets than this are lost in a row */

/* ---- packet geometry (kinect-v1-protocol.md#frame-sizes-and-packet-counts) ---- */
#define KIN_DEPTH_PKT_BYTES 1760u      /* a full depth packet: 12 + 1748 */
#define KIN_VIDEO_PKT_BYTES 1920u      /* a full video packet: 12 + 1908 */
#define KIN_DEPTH_PKT_DATA 1748u       /* frame bytes per full depth packet */
#define KIN_VIDEO_PKT_DATA 1908u       /* frame bytes per full video packet */
/* Frame bytes of the modes: w * h * bits / 8. 11-bit depth 640x480 = 422400 bytes = 242 packets
 * (241 x 1748 + 1132); Bayer 640x480 = 307200 = 162 packets (161 x 1908 + 12). */
#define KIN_FRAME_BYTES(w, h, bits) ((uint32_t)(w) * (uint32_t)(h) * (bits) / 8u)

/* Decoded iso packet header (host order). */
struct kin_pkt_hdr {
    uint8_t flag, seq;
    uint16_t len;       /* total packet length claimed by the device (bytes 6-7, big-endian) */
    uint32_t timestamp; /* bytes 8-11, little-endian */
};
static inline int kin_pkt_magic_ok(const uint8_t *p) { return p[0] == KIN_RPL_MAGIC0 && p[1] == KIN_RPL_MAGIC1; }
/* p: at least KIN_PKT_HDR_BYTES bytes. */
static inline struct kin_pkt_hdr kin_pkt_hdr_get(const uint8_t *p)
{
    struct kin_pkt_hdr h;
    h.flag = p[KIN_PKT_OFF_FLAG];
    h.seq = p[KIN_PKT_OFF_SEQ];
    h.len = avb_be16(p + KIN_PKT_OFF_LEN);
    h.timestamp = avb_le32(p + KIN_PKT_OFF_TS);
    return h;
}

/* ---- 1414 motor device, control requests on EP0 (kinect-v1-protocol.md#motor-device-1414) ---- */
#define KIN_MOTOR_RT_OUT 0x40          /* bmRequestType vendor OUT */
#define KIN_MOTOR_RT_IN 0xC0           /* bmRequestType vendor IN */
#define KIN_MOTOR_SET_LED 0x06         /* wValue = LED code (enum kin_led) */
#define KIN_MOTOR_SET_TILT 0x31        /* wValue = (int16)(2 x degrees) */
#define KIN_MOTOR_GET_STATE 0x32       /* 10 bytes IN */
#define KIN_MOTOR_READY 0x10           /* 1 byte IN, 0x22 (never sent by the driver; the shim answers it) */
#define KIN_MOTOR_READY_VAL 0x22
#define KIN_MOTOR_STATE_BYTES 10
#define KIN_MOTOR_STATE_ACCEL 2        /* 3 x int16 BIG-endian accel x, y, z at 2, 4, 6 */
#define KIN_MOTOR_STATE_TILT 8         /* int8 tilt in half degrees */
#define KIN_MOTOR_STATE_STATUS 9       /* 0 stopped, 1 at limit, 4 moving */
#define KIN_TILT_MAX_DEG 31            /* tilt range -31..+31 degrees */

/* ---- 1473/K4W: motor, LED, accelerometer over the audio device's bulk endpoints
 *      (kinect-v1-protocol.md#motor-over-the-audio-device) ---- */
#define KIN_ALT_CMD_MAGIC 0x06022009u  /* command word 0; then tag, arg1, cmd, arg2 (u32 LE each) */
#define KIN_ALT_RPL_MAGIC 0x0A6FE000u  /* status reply word 0; then tag, status (0 = ok) */
#define KIN_ALT_OFF_TAG 4
#define KIN_ALT_OFF_ARG1 8
#define KIN_ALT_OFF_CMD 12
#define KIN_ALT_OFF_ARG2 16
#define KIN_ALT_OFF_STATUS 8           /* of the status reply */
#define KIN_ALT_CMD_BYTES 20           /* a command as sent */
#define KIN_ALT_STATE_CMD_BYTES 16     /* the state read sends only the first 16 bytes */
#define KIN_ALT_RPL_BYTES 12           /* the status reply */
#define KIN_ALT_LED 0x10               /* arg2 = KIN_ALT_LED_* */
#define KIN_ALT_TILT 0x803B            /* arg2 = int32 degrees (out of range refused) */
#define KIN_ALT_STATE 0x8032           /* arg1 = reply bytes (104) */
#define KIN_ALT_STATE_BYTES 104        /* state data before the status reply */
#define KIN_ALT_STATE_ACCEL 16         /* 3 x int32 LE accel x, y, z */
#define KIN_ALT_STATE_TILT 28          /* int32 LE tilt in whole degrees */
#define KIN_ALT_LED_OFF 1
#define KIN_ALT_LED_BLINK_GREEN 2
#define KIN_ALT_LED_GREEN 3
#define KIN_ALT_LED_RED 4
#define KIN_ALT_TIMEOUT_MS 250         /* the longer of libfreenect's 100/250 ms */

#define KIN_COUNTS_PER_G 819           /* accelerometer counts per g (Kionix KXSD9 brief, as libfreenect) */
#endif
