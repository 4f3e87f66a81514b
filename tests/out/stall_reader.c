/* SPDX-License-Identifier: Apache-2.0 */
/* stall_reader.c — a display controller that stops reading, for the bench:
 *
 *   stall_reader DEV READ_S STALL_S
 *
 * Decodes the line for READ_S seconds, then reads nothing for STALL_S seconds (the line and the
 * kernel buffers fill up), then decodes again until the input ends (4 s without a byte). Prints
 * one line per phase: frames, CRC errors, gaps and frames lost. */
#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>
#include "core/clock.h"
#include "out/proto_dec.h"
#include "out/serial.h"

int main(int argc, char **argv)
{
    if (argc != 4) { fprintf(stderr, "usage: stall_reader DEV READ_S STALL_S\n"); return 2; }
    struct ser s;
    ser_init(&s, argv[1], 921600, 0);
    if (ser_open(&s)) return 1;
    static struct proto_dec d;
    proto_dec_init(&d);
    double read_s = atof(argv[2]), stall_s = atof(argv[3]);
    uint64_t t0 = avb_now_ns(), last = t0;
    uint64_t stall_at = t0 + (uint64_t)(read_s * 1e9), resume_at = stall_at + (uint64_t)(stall_s * 1e9);
    int phase = 0;
    struct proto_dec_stats mark = d.st;
    for (;;) {
        uint64_t now = avb_now_ns();
        if (phase == 0 && now >= stall_at) {
            printf("reader: before the stall: %u frames, %u CRC errors, %u gaps\n", d.st.frames, d.st.crc_errors, d.st.seq_gaps);
            fflush(stdout);
            phase = 1;
            mark = d.st;
        }
        if (phase == 1) {
            if (now < resume_at) { usleep(20000); continue; }
            printf("reader: stalled %.1f s, reading again\n", stall_s);
            fflush(stdout);
            phase = 2;
            last = now;
        }
        struct pollfd p = { s.fd, POLLIN, 0 };
        if (poll(&p, 1, 50) <= 0) {
            if (now - last > 4000000000ull) break;
            continue;
        }
        uint8_t buf[4096];
        ssize_t k = read(s.fd, buf, sizeof buf);
        if (k < 0 && errno == EAGAIN) continue;
        if (k <= 0) break;
        last = now;
        for (ssize_t i = 0; i < k; i++) proto_dec_byte(&d, buf[i]);
    }
    printf("reader: after the stall: %u frames, %u CRC errors, %u COBS errors, %u gaps, %u frames lost (frames the box dropped while the line was full never got a sequence number)\n",
           d.st.frames - mark.frames, d.st.crc_errors - mark.crc_errors, d.st.cobs_errors - mark.cobs_errors,
           d.st.seq_gaps - mark.seq_gaps, d.st.frames_lost - mark.frames_lost);
    return 0;
}
