/* SPDX-License-Identifier: Apache-2.0 */
/* proto.h — the display-controller wire protocol, version 1 (docs/protocol.md has the byte tables
 * and the hex test vectors).
 *
 * A frame on the line is COBS(payload || crc16_be) followed by one 0x00. crc16 is CRC-16/CCITT-FALSE
 * (poly 0x1021, init 0xFFFF, no reflection, no xorout; "123456789" -> 0x29B1) of the payload, sent
 * big-endian, so the CRC over payload || crc is 0. Inside the payload every multi-byte field is
 * little-endian (the byte order of the ARM and x86 controllers that read it).
 *
 * Payload: a 12-byte header
 *    0 u8  version (PROTO_VERSION = 1)      8 u8  n_faces (0..PROTO_MAX_FACES; 0 in a status frame)
 *    1 u8  type (PROTO_T_FACES, _STATUS)    9 u8  n_au (AU weights per face, 0..PROTO_MAX_AU)
 *    2 u16 seq (every frame on this link)  10 u8  n_arkit (0 or PROTO_ARKIT_N per face)
 *    4 u32 t_us (box monotonic clock)      11 u8  reserved, 0 (receivers ignore it)
 * then for PROTO_T_FACES n_faces records of PROTO_FACE_FIXED + n_au + n_arkit bytes:
 *    0 u16 track id   2 u8 flags (PROTO_F_*)   3 i16 yaw, pitch, roll in 1/100 degree
 *    9 i16 x, y, z of the head in mm (camera frame: x right, y down, z away from the camera)
 *   15 u8 AU weights [n_au] in PROTO_AU order, then u8 ARKit weights [n_arkit] in PROTO_ARKIT order;
 *      a weight w in 0..1 is sent as round(w * 255): 255 = 1.0, 128 = 0.502.
 * or for PROTO_T_STATUS the PROTO_STATUS_BODY bytes of struct proto_status (layout in the .md).
 * Worked example: a face at yaw -6.25 degrees carries yaw_cdeg = -625 = bytes 8F FD.
 *
 * Portable: C99, <stdint.h>/<stddef.h> only, no allocation, no OS calls, so proto.h, proto_cobs.c,
 * proto_dec.h and proto_dec.c build unchanged for a microcontroller. */
#ifndef AVB_PROTO_H
#define AVB_PROTO_H
#include <stddef.h>
#include <stdint.h>

#define PROTO_VERSION 1
#define PROTO_HEADER 12
#define PROTO_FACE_FIXED 15
#define PROTO_MAX_FACES 4
#define PROTO_MAX_AU 32
#define PROTO_ARKIT_N 52
#define PROTO_STATUS_BODY 22
#define PROTO_CRC_BYTES 2
/* Largest payload (without CRC): 12 + 4 x (15 + 32 + 52) = 408 bytes. */
#define PROTO_MAX_PAYLOAD (PROTO_HEADER + PROTO_MAX_FACES * (PROTO_FACE_FIXED + PROTO_MAX_AU + PROTO_ARKIT_N))
/* COBS adds one code byte, plus one per full 254-byte block; the line adds the 0x00 delimiter. */
#define PROTO_COBS_MAX(n) ((n) + 1 + (n) / 254)
#define PROTO_MAX_WIRE (PROTO_COBS_MAX(PROTO_MAX_PAYLOAD + PROTO_CRC_BYTES) + 1)

enum proto_type { PROTO_T_FACES = 1, PROTO_T_STATUS = 2 };

/* Face flags. */
enum {
    PROTO_F_OCCLUDED = 0x01,  /* at least PROTO_OCCLUDED_POINTS of the 68 landmarks are occluded (depth) */
    PROTO_F_LOW_CONF = 0x02,  /* pose from the image alone (no depth) or no pose this frame */
    PROTO_F_NEW = 0x04,       /* first frame of this track id on the link */
    PROTO_F_LEAVING = 0x08,   /* the track is coasting: not fitted this frame, dropped soon unless found */
    PROTO_F_NO_POSE = 0x10,   /* angles and position are 0, not measured */
    PROTO_F_NO_AU = 0x20,     /* the AU and ARKit weights are 0, not measured */
    PROTO_F_DEPTH = 0x40,     /* the pose comes from the 3D fit on depth */
};
#define PROTO_OCCLUDED_POINTS 6

/* Sensor states of the status frame. */
/* LOST: the Kinect left mid-stream; the box runs on, reconnects when it is back (then STREAMING again). */
enum { PROTO_SENSOR_STARTING = 0, PROTO_SENSOR_STREAMING = 1, PROTO_SENSOR_STALLED = 2, PROTO_SENSOR_GONE = 3,
       PROTO_SENSOR_LOST = 4 };
/* Fault bits of the status frame. */
enum {
    PROTO_FAULT_SENSOR = 0x0001,   /* no camera frame for more than a second, or the Kinect left (lost or gone) */
    PROTO_FAULT_BEHIND = 0x0002,   /* the loop dropped camera frames in the last second */
    PROTO_FAULT_LINK = 0x0004,     /* this link dropped frames in the last second (receiver not reading) */
    PROTO_FAULT_GPIO = 0x0008,     /* the GPIO lines could not be driven */
    PROTO_FAULT_UDP = 0x0010,      /* a UDP output failed to send in the last second */
    PROTO_FAULT_FACES = 0x0020,    /* the face stages are off (faces.enabled = false) */
};

/* AU channel order of the n_au weights (the first n_au of this list; v1 boxes send all 30). */
#define PROTO_AU_LIST(X) X(AU01_L) X(AU01_R) X(AU02_L) X(AU02_R) X(AU04_L) X(AU04_R) X(AU05_L) X(AU05_R) \
    X(AU06_L) X(AU06_R) X(AU07_L) X(AU07_R) X(AU09_L) X(AU09_R) X(AU10_L) X(AU10_R) X(AU12_L) X(AU12_R) \
    X(AU14_L) X(AU14_R) X(AU15_L) X(AU15_R) X(AU17) X(AU20_L) X(AU20_R) X(AU23) X(AU25) X(AU26) \
    X(AU45_L) X(AU45_R)

/* ARKit order of the n_arkit weights: Apple's ARFaceAnchor names, Live Link order. */
#define PROTO_ARKIT_LIST(X) X(eyeBlinkLeft) X(eyeLookDownLeft) X(eyeLookInLeft) X(eyeLookOutLeft) \
    X(eyeLookUpLeft) X(eyeSquintLeft) X(eyeWideLeft) X(eyeBlinkRight) X(eyeLookDownRight) X(eyeLookInRight) \
    X(eyeLookOutRight) X(eyeLookUpRight) X(eyeSquintRight) X(eyeWideRight) X(jawForward) X(jawLeft) X(jawRight) \
    X(jawOpen) X(mouthClose) X(mouthFunnel) X(mouthPucker) X(mouthLeft) X(mouthRight) X(mouthSmileLeft) \
    X(mouthSmileRight) X(mouthFrownLeft) X(mouthFrownRight) X(mouthDimpleLeft) X(mouthDimpleRight) \
    X(mouthStretchLeft) X(mouthStretchRight) X(mouthRollLower) X(mouthRollUpper) X(mouthShrugLower) \
    X(mouthShrugUpper) X(mouthPressLeft) X(mouthPressRight) X(mouthLowerDownLeft) X(mouthLowerDownRight) \
    X(mouthUpperUpLeft) X(mouthUpperUpRight) X(browDownLeft) X(browDownRight) X(browInnerUp) \
    X(browOuterUpLeft) X(browOuterUpRight) X(cheekPuff) X(cheekSquintLeft) X(cheekSquintRight) \
    X(noseSneerLeft) X(noseSneerRight) X(tongueOut)
#define PROTO__ENUM(n) PROTO_ARKIT_##n,
enum proto_arkit { PROTO_ARKIT_LIST(PROTO__ENUM) PROTO_ARKIT_COUNT };
#undef PROTO__ENUM
#define PROTO__ENUM(n) PROTO_AU_##n,
enum proto_au { PROTO_AU_LIST(PROTO__ENUM) PROTO_AU_COUNT };
#undef PROTO__ENUM

/* "AU12_L", "mouthSmileLeft": the names of the positions (proto_names.c, host side). */
extern const char *const proto_au_names[PROTO_AU_COUNT];
extern const char *const proto_arkit_names[PROTO_ARKIT_N];

struct proto_header {
    uint8_t version, type;
    uint16_t seq;
    uint32_t t_us;
    uint8_t n_faces, n_au, n_arkit;
};

/* One face as it is on the wire (decoded). */
struct proto_face {
    uint16_t id;
    uint8_t flags;
    int16_t yaw_cdeg, pitch_cdeg, roll_cdeg;
    int16_t t_mm[3];
    uint8_t au_u8[PROTO_MAX_AU];
    uint8_t arkit_u8[PROTO_ARKIT_N];
};

struct proto_status {
    uint16_t fps_c;           /* processed video frames per second x 100, over the last second */
    uint32_t frames;          /* video frames processed since start */
    uint32_t dropped;         /* camera frames dropped (damaged, or the loop behind) since start */
    uint32_t link_dropped;    /* frames this link did not send (receiver not reading) since start */
    uint8_t sensor;           /* PROTO_SENSOR_* */
    uint16_t faults;          /* PROTO_FAULT_* */
    uint32_t uptime_s;
};

/* A whole decoded message. */
struct proto_msg {
    struct proto_header h;
    struct proto_face face[PROTO_MAX_FACES];
    struct proto_status status;
};

/* CRC-16/CCITT-FALSE, chainable: crc = proto_crc16(0xFFFF, p, n). */
uint16_t proto_crc16(uint16_t crc, const uint8_t *p, size_t n);
/* COBS: out holds PROTO_COBS_MAX(n) bytes; returns the encoded length (no 0x00 in it). */
size_t proto_cobs_encode(const uint8_t *in, size_t n, uint8_t *out);
/* Decodes n encoded bytes (no delimiter) into out (at most cap bytes; in place allowed: out == in).
 * Returns the decoded length, or -1 when the input holds a 0x00, a code runs past the end or the
 * output would exceed cap. */
long proto_cobs_decode(const uint8_t *in, size_t n, uint8_t *out, size_t cap);

/* Payload bytes of a faces frame with these counts (without CRC). */
static inline size_t proto_faces_payload(int n_faces, int n_au, int n_arkit)
{
    return PROTO_HEADER + (size_t)n_faces * (size_t)(PROTO_FACE_FIXED + n_au + n_arkit);
}
/* Bytes on the line (COBS, CRC, delimiter) of a payload of n bytes: exact upper bound. */
static inline size_t proto_wire_bytes(size_t payload)
{
    return PROTO_COBS_MAX(payload + PROTO_CRC_BYTES) + 1;
}
#endif
