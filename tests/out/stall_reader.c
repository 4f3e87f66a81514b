/* SPDX-License-Identifier: Apache-2.0 */
/* stall_reader.c — a display controller that stops reading, for the bench:
 *
 *   stall_reader PATHFILE READ_S STALL_S
 *
 * Opens a pseudo-terminal, writes the path of its terminal side (the box's --serial) to PATHFILE
 * and holds the other side: from the first byte on it decodes for READ_S seconds, then reads
 * nothing for STALL_S seconds (the kernel's pty buffer, about 64 KB, fills and the box's writes
 * find the line full), then decodes again until the input ends (4 s without a byte). Prints one
 * line per phase: frames, CRC errors, gaps. */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>
#include "core/clock.h"
#include "out/proto_dec.h"
#include "out/serial.h"

int main(int argc, char **argv)
{
    if (argc != 4) { fprintf(stderr, "usage: stall_reader PATHFILE READ_S STALL_S\n"); return 2; }
    struct ser s;
    s.fd = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (s.fd < 0 || grantpt(s.fd) || unlockpt(s.fd)) { perror("posix_openpt"); return 1; }
    FILE *pf = fopen(argv[1], "w");
    if (!pf) { perror(argv[1]); return 1; }
    fprintf(pf, "%s\n", ptsname(s.fd));
    fclose(pf);
    /* keep the terminal side open once too, so the box's close never hangs up the pair */
    int keep = open(ptsname(s.fd), O_RDWR | O_NOCTTY);
    static struct proto_dec d;
    proto_dec_init(&d);
    double read_s = atof(argv[2]), stall_s = atof(argv[3]);
    uint64_t t0 = 0, last = avb_now_ns();
    uint64_t stall_at = UINT64_MAX, resume_at = UINT64_MAX;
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
            if (t0 && now - last > 4000000000ull) break;
            continue;
        }
        uint8_t buf[4096];
        ssize_t k = read(s.fd, buf, sizeof buf);
        if (k < 0 && errno == EAGAIN) continue;
        if (k <= 0) break;
        last = now;
        if (!t0) {
            t0 = now;
            stall_at = t0 + (uint64_t)(read_s * 1e9);
            resume_at = stall_at + (uint64_t)(stall_s * 1e9);
        }
        for (ssize_t i = 0; i < k; i++) proto_dec_byte(&d, buf[i]);
    }
    if (keep >= 0) close(keep);
    printf("reader: after the stall: %u frames, %u CRC errors, %u COBS errors, %u gaps, %u frames lost (frames the box dropped while the line was full never got a sequence number)\n",
           d.st.frames - mark.frames, d.st.crc_errors - mark.crc_errors, d.st.cobs_errors - mark.cobs_errors,
           d.st.seq_gaps - mark.seq_gaps, d.st.frames_lost - mark.frames_lost);
    return 0;
}
