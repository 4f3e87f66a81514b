/* SPDX-License-Identifier: Apache-2.0 */
/* crc32.h — CRC-32 (IEEE 802.3, as zlib's crc32: reflected polynomial 0xEDB88320, init and xorout
 * 0xFFFFFFFF), chainable: crc = avb_crc32(crc, p, n) starting from 0; avb_crc32(0, "123456789", 9)
 * == 0xCBF43926. Slicing-by-8 (about 1 GB/s here), so checking a 100 MB model blob at load stays
 * well inside its time budget. The 8 KB of tables are built once, on first use (pthread_once).
 * The one CRC of the project: every blob format (landmarks, detector, basis) uses it. */
#ifndef AVB_CRC32_H
#define AVB_CRC32_H
#include <stddef.h>
#include <stdint.h>

uint32_t avb_crc32(uint32_t crc, const void *data, size_t len);
#endif
