/* SPDX-License-Identifier: Apache-2.0 */
/* proto_portable.c — the display controller's decoder sources exactly as a microcontroller build
 * compiles them: freestanding C99, pedantic, nothing else (tests/out/module.mk sets the flags). */
#include "out/proto_cobs.c"
#include "out/proto_dec.c"
