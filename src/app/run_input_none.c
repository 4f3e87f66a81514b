/* SPDX-License-Identifier: Apache-2.0 */
/* run_input_none.c — `avatarbox run --input` in a kiosk build: the OpenCV video/image input is
 * host-only (src/host/cmd/run_input.c), so the kiosk answers the option with a message naming it.
 * It is a usage error of this build, detected before any device or file is opened: the process
 * exits 2 like every other usage error (cmd_run would turn a returned error into 1). */
#include <stdio.h>
#include <stdlib.h>
#include "app/appliance.h"
#include "app/commands.h"
#include "board.h"

int avb_run_input(const struct avb_settings *s, const char *spec, const char *overlay, const char *au_csv, int realtime)
{
    (void)s; (void)overlay;
    (void)au_csv; (void)realtime;
    fprintf(stderr, "avatarbox run: --input %s: video, image and webcam input is host-only; this build "
            "(board %s, " AVB_BUILD_KIND ") leaves it out: use the host build (make, build/avatarbox)\n",
            spec, BOARD_NAME);
    exit(2);
}
