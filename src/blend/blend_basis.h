/* SPDX-License-Identifier: Apache-2.0 */
/* blend_basis.h — the universal blendshape basis blob (made offline by `avatarbox basis`, read at init).
 *
 * Units and Q format: positions and deltas are millimetres in Q10 (mm_q10: 1 LSB = 1/1024 mm).
 *   Worked example: an int16 delta of 2048 is +2.000 mm; -512 is -0.500 mm. The int16 range is
 *   +/-32 mm, which holds the largest displacement of the basis (jaw drop, 12 mm at the chin); the
 *   generator refuses a basis with a larger delta. Neutral positions are int32 mm_q10 (the face is
 *   177 mm tall). Rounding each delta to the nearest LSB costs at most 0.49 um.
 * Axes: +x = the subject's left, +y up, +z out of the face (towards the viewer).
 *
 * Layout (little endian; offsets in bytes):
 *   header, 32 bytes:
 *     0  u32 magic   "AVBS" (0x53425641)        12 u16 n_triangles
 *     4  u16 version (1)                        14 u8  delta_frac_bits (10 = mm_q10)
 *     6  u16 header_size (32)                   15 u8  unit (1 = millimetre)
 *     8  u16 n_vertices (<= 1024)               16 u32 payload_size (bytes after the header)
 *    10  u16 n_targets (<= 64)                  20 u32 crc32 (IEEE 802.3, as zlib) of the payload
 *                                               24 u16 n_landmarks (0..128; 68 = iBUG)
 *                                               26 u8[6] reserved, zero
 *   payload:
 *     n_targets x 32 bytes   names, ASCII, NUL-padded ("AU12", "mouthSmileLeft")
 *     n_targets x 4 bytes    meta: u8 set (0 FACS AU, 1 ARKit), u8 side (0 both/none, 1 left,
 *                            2 right), u8 au (FACS AU number, 0 if none), u8 reserved
 *     n_vertices x 3 x i32   neutral positions, mm_q10
 *     n_triangles x 3 x u16  triangles (counter-clockwise seen from +z), vertex indices
 *     n_landmarks x u16      the vertex of each landmark (the control points of the generator)
 *     n_targets x n_vertices x 3 x i16   deltas dv, mm_q10, target-major
 *
 * A basis holds two sets: the FACS AU targets and the ARKit targets the AU table drives. They
 * describe the same motions twice (AU12 = mouthSmileLeft + mouthSmileRight); a consumer drives
 * one set and leaves the other at weight 0.
 * Limits: the loader checks magic, version, sizes, counts, names (printable, NUL-terminated,
 * unique), triangle indices and the CRC, and logs what is wrong with the file name. */
#ifndef AVB_BLEND_BASIS_H
#define AVB_BLEND_BASIS_H
#include <stddef.h>
#include <stdint.h>
#include "core/arena.h"
#include "core/crc32.h"  /* avb_crc32: the checksum of this format */

#define BLEND_MAGIC 0x53425641u     /* "AVBS" read as a little-endian u32 */
#define BLEND_VERSION 1
#define BLEND_HEADER_SIZE 32
#define BLEND_NAME_LEN 32
#define BLEND_MAX_VERTICES 1024
#define BLEND_MAX_TARGETS 64
#define BLEND_MAX_LANDMARKS 128
#define BLEND_DELTA_FRAC_BITS 10    /* mm_q10 */
#define BLEND_UNIT_MM 1

enum blend_set { BLEND_SET_AU = 0, BLEND_SET_ARKIT = 1 };
enum blend_side { BLEND_SIDE_BOTH = 0, BLEND_SIDE_LEFT = 1, BLEND_SIDE_RIGHT = 2 };

struct blend_target_meta {
    uint8_t set, side, au, reserved;
};

/* A parsed basis. The pointers point into the blob (which stays owned by the caller or arena). */
struct blend_basis {
    int n_vertices, n_targets, n_triangles, n_landmarks;
    const char (*names)[BLEND_NAME_LEN];
    const struct blend_target_meta *meta;
    const int32_t *neutral_mm_q10;     /* n_vertices * 3 */
    const uint16_t *triangles;         /* n_triangles * 3 */
    const uint16_t *landmarks;         /* n_landmarks */
    const int16_t *dv_mm_q10;          /* n_targets * n_vertices * 3 */
};


/* Size of a blob with these counts. */
size_t blend_blob_size(int n_vertices, int n_targets, int n_triangles, int n_landmarks);

/* Validates the blob (what names the source in error logs) and fills *b with pointers into it.
 * The blob must be 4-byte aligned. Returns 0, -EINVAL (bad content) or -EOVERFLOW (limits). */
int blend_basis_parse(const void *blob, size_t len, const char *what, struct blend_basis *b);

/* Reads the file into memory carved from the arena (before it is sealed) and parses it.
 * Returns 0, -errno of open/read, -ENOMEM or a parse error. */
int blend_basis_load(struct avb_arena *a, const char *path, struct blend_basis *b);

/* Index of the target with this name, or -ENOENT. */
int blend_basis_find(const struct blend_basis *b, const char *name);
/* Index of the AU-set target of FACS AU number au (e.g. 12), or -ENOENT. */
int blend_basis_find_au(const struct blend_basis *b, int au);
#endif
