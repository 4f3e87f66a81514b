/* SPDX-License-Identifier: Apache-2.0 */
/* rp_gen.h — small trap captures for the replay shim tests, written with the cap_pcap writer API.
 * Not a Kinect synthesiser (that is src/host/capture/cap_synth): the iso packets here carry a
 * checkable pattern instead of frames, so every byte the shim delivers can be verified.
 *
 * Layout: bus 1, motor at address 3 (opt), camera at 5. Optional GET_DESCRIPTOR enumeration; the
 * camera's GM commands with tags 0.. and resolution 1 / fps 30 in the 0x16 requests (a different
 * payload than libfreenect 0.5.3 sends, to test matching by parameter id); a "not ready" 0-byte
 * read before each reply; a motor state read and a stalled motor request 0xC0/0x10; then iso
 * completions, 16 packets per URB (slot 1920), depth on 0x82 and video on 0x81.
 * Packet g (global index on its endpoint): length rpg_pkt_len(g) (0 for every 5th), header
 * 'R','B',0,flag (start g%8==0, end g%8==7, else middle; stream nibble 7 depth / 8 video),0,
 * seq g&255, BE length, LE32 g; payload byte j = (g*7 + j + ep) & 255. */
#ifndef AVB_RP_GEN_H
#define AVB_RP_GEN_H
#include <stdint.h>

#define RPG_BUS 1
#define RPG_CAM 5
#define RPG_MOTOR 3
#define RPG_PKTS 16
#define RPG_SLOT 1920
#define RPG_SERIAL "GENSERIAL0000001"
#define RPG_REG_READ 0x1234  /* recorded 0x02 read of this register returns RPG_REG_VALUE */
#define RPG_REG_VALUE 0xBEEF

struct rpg_opts {
    int descriptors;       /* write the enumeration */
    int motor;             /* a motor device with traffic */
    int depth_urbs, video_urbs;
    int64_t gap_us;        /* capture time between URBs of one endpoint (default 2000) */
    int big_gap_after;     /* URBs from this index on are delayed by big_gap_us (-1: none) */
    int64_t big_gap_us;
    int stall_urb;         /* depth URB completing -EPIPE (-1: none) */
    int gone_urb;          /* depth URB at which the device leaves, -ESHUTDOWN (-1: none) */
    int noise;             /* what a real usbmon0 capture adds: iso submits with descriptors, a
                              device at address 0, a mouse on bus 2 (interrupt IN), an 'E' event */
};

void rpg_defaults(struct rpg_opts *o);
int rpg_write(const char *path, const struct rpg_opts *o);
uint32_t rpg_pkt_len(uint32_t g);
/* Checks one delivered packet against the pattern; returns 0 or the first bad byte index + 1. */
int rpg_check_pkt(uint8_t ep, uint32_t g, const uint8_t *p, uint32_t len);
/* Recorded GM reply payload sizes (without the 8-byte header). */
#define RPG_LEN_PAD 8
#define RPG_LEN_FIXED 322
#define RPG_LEN_REG 118
#define RPG_LEN_SHIFT 4
#endif
