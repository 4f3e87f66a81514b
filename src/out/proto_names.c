/* SPDX-License-Identifier: Apache-2.0 */
/* proto_names.c — the names of the AU and ARKit weight positions of the protocol (host side: logs,
 * VMC, the reference display; a controller does not need the strings). */
#include "out/proto.h"

#define NAME(n) #n,
const char *const proto_au_names[PROTO_AU_COUNT] = { PROTO_AU_LIST(NAME) };
const char *const proto_arkit_names[PROTO_ARKIT_N] = { PROTO_ARKIT_LIST(NAME) };
#undef NAME
