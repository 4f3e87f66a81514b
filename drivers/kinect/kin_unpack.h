/* SPDX-License-Identifier: Apache-2.0 */
/* kin_unpack.h — pure pixel unpackers for the Kinect v1 wire formats
 * (docs/reference/kinect-v1-protocol.md#pixel-formats). No allocation.
 *
 * Packed depth/IR is one MSB-first bit stream: 11-bit = 8 pixels per 11 bytes (pixel 0 = byte 0 as
 * its high 8 bits + the top 3 bits of byte 1), 10-bit = 4 pixels per 5 bytes (V4L2 Y10BPACK).
 * n_pixels must be a multiple of 8 (11-bit) or 4 (10-bit); the input must hold n*bits/8 bytes.
 * Bayer is GRBG: even rows G R G R.., odd rows B G B G... kin_bayer_to_rgb is the bilinear demosaic
 * libfreenect uses: every site keeps its own colour, the two others are averages of the 2 or 4
 * nearest sites of that colour computed as averages of pair averages with truncation, borders
 * mirrored (row -1 = row 1, column -1 = column 1) — so re-mosaicking its output gives the input back.
 * kin_bayer_to_grey is BT.601 luma of that RGB: (77 R + 150 G + 29 B + 128) >> 8.
 * width and height must be even and >= 2. */
#ifndef AVB_KIN_UNPACK_H
#define AVB_KIN_UNPACK_H
#include <stddef.h>
#include <stdint.h>

int kin_unpack11(const uint8_t *in, size_t in_len, uint16_t *out, size_t n_pixels);
/* The core of kin_unpack11, unchecked: groups x 11 bytes -> groups x 8 values (the one-pass
 * decoder's scalar path uses it too). */
void kin_unpack11_groups(const uint8_t *in, uint16_t *out, size_t groups);
int kin_unpack10(const uint8_t *in, size_t in_len, uint16_t *out, size_t n_pixels);
/* 10-bit packed IR -> 8 bits (the top 8 bits of each value, as libfreenect's IR_8BIT). */
int kin_ir10_to_8(const uint8_t *in, size_t in_len, uint8_t *out, size_t n_pixels);
int kin_bayer_to_rgb(const uint8_t *in, uint8_t *rgb, int width, int height);
int kin_bayer_to_grey(const uint8_t *in, uint8_t *grey, int width, int height);
#endif
