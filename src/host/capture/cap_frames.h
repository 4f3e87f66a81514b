/* SPDX-License-Identifier: Apache-2.0 */
/* cap_frames.h — frames for the capture synthesiser: 11-bit depth packing, RGB re-mosaicking at
 * GRBG sites, and sequences of frame files (what `avatarbox synth --depth/--bayer/--rgb` reads).
 *
 * File formats, recognised by content (docs/reference/kinect-v1-protocol.md#pixel-formats, #fakenect-recordings):
 *   depth: raw packed 11-bit (422400 bytes, webnect layout); raw 16-bit host-endian (614400);
 *          fakenect PGM "P5 640 480 65535" + 614400 bytes host-endian uint16 (values <= 2047).
 *   bayer: raw GRBG 640x480 (307200 bytes); PGM "P5 640 480 255".
 *   rgb:   PPM "P6 640 480 255" (fakenect r-*.ppm); raw RGB24 (921600 bytes). Re-mosaicked.
 * A sequence is one file, a comma-separated list, a list file (*.txt / *.lst: one path per line,
 * relative to the list, '#' comments), or a directory (a fakenect dir with INDEX.txt: its d- or r-
 * entries in order; otherwise every regular file, sorted by name). Frame i of the synthesis is
 * file i mod count; files are read when needed (one scratch buffer, no whole sequence in RAM).
 * Errors are logged once with the file name and what is wrong, and returned as -EINVAL/-errno. */
#ifndef AVB_CAP_FRAMES_H
#define AVB_CAP_FRAMES_H
#include <stddef.h>
#include <stdint.h>
#include "capture/cap_synth.h"

/* 640x480 values (low 11 bits used) <-> 422400 bytes, MSB-first bit stream, 8 pixels in 11 bytes. */
void cap_depth_pack11(const uint16_t *px, uint8_t *packed);
void cap_depth_unpack11(const uint8_t *packed, uint16_t *px);
/* 640x480 RGB24 -> GRBG Bayer: even rows G R G R..., odd rows B G B G... (each site keeps its own colour). */
void cap_rgb_to_bayer(const uint8_t *rgb, uint8_t *bayer);

enum cap_frame_kind { CAP_FRAMES_DEPTH, CAP_FRAMES_BAYER, CAP_FRAMES_RGB };

struct cap_frame_seq;
int cap_frame_seq_open(const char *spec, enum cap_frame_kind kind, struct cap_frame_seq **out);
size_t cap_frame_seq_count(const struct cap_frame_seq *q);
const char *cap_frame_seq_name(const struct cap_frame_seq *q, size_t i);
/* Loads frame index % count into dst (CAP_DEPTH_FRAME_BYTES packed or CAP_BAYER_FRAME_BYTES). */
int cap_frame_seq_load(struct cap_frame_seq *q, uint32_t index, uint8_t *dst);
void cap_frame_seq_close(struct cap_frame_seq *q);

/* A cap_frame_fn over two sequences: ctx is struct cap_frame_seq *seqs[2] (depth, video). */
int cap_frame_seq_source(void *ctx, enum cap_stream s, uint32_t index, uint8_t *dst, size_t len);
#endif
