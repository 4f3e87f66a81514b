/* SPDX-License-Identifier: Apache-2.0 */
/* fault_relay.c — a line with faults between the box and a display, for tests:
 *
 *   fault_relay IN OUT CLEAN.log [--every N] [--seed S] [--idle-ms MS]
 *
 * Reads the box's bytes from tty IN, cuts them into frames at each 0x00, writes the payload of
 * every frame that arrived intact (COBS and CRC fine) as "P <hex>" to CLEAN.log, and writes the
 * frames to tty OUT, damaging one in N on average (default 5) in one of five ways: one bit
 * flipped, three bits flipped, one byte dropped, a burst of 1..40 random bytes (zeros included)
 * inserted, the delimiter dropped (two frames merge). Ends after MS ms without input (default
 * 4000) or on SIGTERM, printing "relay: frames=N damaged=N bit=N bits3=N byte_lost=N garbage=N
 * delimiter_lost=N". */
#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "core/clock.h"
#include "out/proto.h"
#include "out/serial.h"

static volatile sig_atomic_t stop;
static void on_term(int s) { (void)s; stop = 1; }
static uint32_t rng = 1;
static uint32_t rnd(void) { rng ^= rng << 13; rng ^= rng >> 17; rng ^= rng << 5; return rng; }

static void put_all(struct ser *o, const uint8_t *p, size_t n)
{
    while (n > 0 && !stop) {
        ssize_t w = ser_write(o, p, n);
        if (w < 0) { fprintf(stderr, "relay: write: %s\n", strerror((int)-w)); stop = 1; return; }
        if (w == 0) { ser_wait_writable(o, 100); continue; }
        p += w;
        n -= (size_t)w;
    }
}

int main(int argc, char **argv)
{
    if (argc < 4) { fprintf(stderr, "usage: fault_relay IN OUT CLEAN.log [--every N] [--seed S] [--idle-ms MS]\n"); return 2; }
    int every = 5, idle_ms = 4000;
    for (int i = 4; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--every")) every = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--seed")) rng = (uint32_t)strtoul(argv[i + 1], NULL, 0) | 1u;
        else if (!strcmp(argv[i], "--idle-ms")) idle_ms = atoi(argv[i + 1]);
    }
    signal(SIGTERM, on_term);
    signal(SIGINT, on_term);
    struct ser in, out;
    ser_init(&in, argv[1], 921600, 0);
    ser_init(&out, argv[2], 921600, 0);
    if (ser_open(&in) || ser_open(&out)) return 1;
    FILE *clean = fopen(argv[3], "w");
    if (!clean) { perror(argv[3]); return 1; }
    static uint8_t fr[8192], dec[8192], line[8192 + 64];
    size_t n = 0;
    unsigned frames = 0, damaged = 0, kinds[5] = { 0 };
    uint64_t last = 0;
    while (!stop) {
        struct pollfd p = { in.fd, POLLIN, 0 };
        int r = poll(&p, 1, 50);
        uint64_t now = avb_now_ns();
        if (r <= 0) {
            if (last && now - last > (uint64_t)idle_ms * 1000000ull) break;
            continue;
        }
        uint8_t buf[4096];
        ssize_t k = read(in.fd, buf, sizeof buf);
        if (k <= 0) { if (k < 0 && errno == EAGAIN) continue; break; }
        last = now;
        for (ssize_t i = 0; i < k; i++) {
            if (n < sizeof fr) fr[n++] = buf[i];
            if (buf[i] != 0) continue;
            size_t len = n;              /* the frame with its delimiter */
            n = 0;
            if (len > 1) {
                long d = proto_cobs_decode(fr, len - 1, dec, sizeof dec);
                if (d >= 2 && proto_crc16(0xFFFF, dec, (size_t)d) == 0) {
                    fputs("P ", clean);
                    for (long j = 0; j < d - 2; j++) fprintf(clean, "%02x", dec[j]);
                    fputc('\n', clean);
                }
                frames++;
            }
            memcpy(line, fr, len);
            if (len > 1 && every > 0 && rnd() % (unsigned)every == 0) {
                int kind = (int)(rnd() % 5);
                size_t at = rnd() % len;
                kinds[kind]++;
                damaged++;
                if (kind == 0) line[at] ^= (uint8_t)(1u << (rnd() % 8));
                else if (kind == 1) for (int b = 0; b < 3; b++) line[rnd() % len] ^= (uint8_t)(1u << (rnd() % 8));
                else if (kind == 2) { memmove(line + at, line + at + 1, len - at - 1); len--; }
                else if (kind == 3) {
                    size_t g = 1 + rnd() % 40;
                    memmove(line + at + g, line + at, len - at);
                    for (size_t j = 0; j < g; j++) line[at + j] = (uint8_t)rnd();
                    len += g;
                } else line[len - 1] = (uint8_t)(1 + rnd() % 255);
            }
            put_all(&out, line, len);
        }
    }
    fclose(clean);
    printf("relay: frames=%u damaged=%u bit=%u bits3=%u byte_lost=%u garbage=%u delimiter_lost=%u\n", frames, damaged,
           kinds[0], kinds[1], kinds[2], kinds[3], kinds[4]);
    return 0;
}
