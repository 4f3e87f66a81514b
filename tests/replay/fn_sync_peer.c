/* SPDX-License-Identifier: Apache-2.0 */
/* fn_sync_peer.c — libfreenect_sync (Debian 0.5.3) under the replay shim: its background thread runs
 * the event loop while this thread sets the tilt and LED and reads the motor state (control
 * transfers from another thread than handle_events). Depth frames must be the pattern of
 * tests/replay/rp_tool frames ((2x + y + 13i) % 2000), each a whole input frame, in order.
 *   fn_sync_peer N      prints "frames F inorder K tilt T accel_y A" and exits 0 when all N match.
 * Only the public libfreenect_sync API is used. */
#include <libfreenect.h>
#include <libfreenect_sync.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

static int frame_index(const uint16_t *px)
{
    int i = px[0] / 13; /* pixel (0,0) of input frame i is 13i */
    for (int y = 0; y < 480; y += 7)
        for (int x = 0; x < 640; x += 5)
            if (px[y * 640 + x] != (uint16_t)((2 * x + y + 13 * i) % 2000)) return -1;
    return i;
}

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 3, inorder = 0, last = -1, frames = 0;
    int tilt = -1000, accel_y = -1;
    for (int k = 0; k < n; k++) {
        void *depth;
        uint32_t ts;
        if (freenect_sync_get_depth(&depth, &ts, 0, FREENECT_DEPTH_11BIT) != 0) {
            fprintf(stderr, "fn_sync_peer: freenect_sync_get_depth failed\n");
            break;
        }
        frames++;
        int i = frame_index(depth);
        if (i > last) { inorder++; last = i; }
        if (freenect_sync_set_tilt_degs(10, 0) != 0) fprintf(stderr, "fn_sync_peer: set_tilt failed\n");
        if (freenect_sync_set_led(LED_GREEN, 0) != 0) fprintf(stderr, "fn_sync_peer: set_led failed\n");
        freenect_raw_tilt_state *st;
        if (freenect_sync_get_tilt_state(&st, 0) == 0) { tilt = st->tilt_angle; accel_y = st->accelerometer_y; }
    }
    freenect_sync_stop();
    printf("frames %d inorder %d tilt %d accel_y %d\n", frames, inorder, tilt, accel_y);
    return frames == n && inorder == n && tilt == 20 && accel_y == 819 ? 0 : 1;
}
