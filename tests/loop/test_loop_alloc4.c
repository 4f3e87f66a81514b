/* SPDX-License-Identifier: Apache-2.0 */
/* test_loop_alloc4.c — test_loop_alloc with four people in the frame: 4 faces tracked, detection,
 * landmarks and pose for each, still no heap allocation over 140 frames. */
#define FRAMES 140
#define CAPTURE "build/test-data/loop4-150.pcap"
#define FACES 4
#include "test_loop_alloc.c"
