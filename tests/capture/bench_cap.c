/* SPDX-License-Identifier: Apache-2.0 */
/* bench_cap.c — figures for the capture code: synthesising one second of Kinect traffic (30 depth
 * + 30 Bayer frames) and reading it back with cap_pcap, next to Wireshark's capinfos reading the
 * same file in the same run (the peer). Prints figures only; nothing is asserted. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "capture/cap_pcap.h"
#include "capture/cap_synth.h"
#include "core/clock.h"

static int frames(void *ctx, enum cap_stream s, uint32_t index, uint8_t *dst, size_t len)
{
    (void)ctx;
    for (size_t i = 0; i < len; i++) dst[i] = (uint8_t)(i * 31u + index + (unsigned)s);
    return 0;
}

int main(void)
{
    const char *path = "/tmp/avb_bench_cap.pcap";
    struct cap_synth_config c;
    cap_synth_defaults(&c);
    c.depth_frames = c.video_frames = 30;
    struct cap_writer *w;
    struct cap_synth_report rep;
    uint64_t t0 = avb_now_ns();
    if (cap_pcap_create(path, 0, &w) || cap_synth_run(&c, frames, NULL, w, NULL, NULL, &rep) || cap_pcap_finish(w)) {
        fprintf(stderr, "bench_cap: synthesis failed\n");
        return 1;
    }
    double t_synth = (double)(avb_now_ns() - t0) / 1e9;
    struct stat st;
    stat(path, &st);
    double mb = (double)st.st_size / 1e6;
    printf("synth: 30+30 frames (1 s of traffic), %llu records, %.1f MB in %.3f s (%.0f MB/s, %.1fx real time)\n",
           (unsigned long long)rep.records, mb, t_synth, mb / t_synth, 1.0 / t_synth);
    double best = 1e9;
    uint64_t n = 0, bytes = 0;
    for (int run = 0; run < 3; run++) {
        struct cap_reader *r;
        t0 = avb_now_ns();
        if (cap_pcap_open(path, &r)) return 1;
        struct usb_event ev;
        n = bytes = 0;
        while (cap_pcap_next(r, &ev) == 1) {
            n++;
            if (ev.data) bytes += ev.data[ev.data_len / 2]; /* touch the data */
        }
        cap_pcap_close(r);
        double t = (double)(avb_now_ns() - t0) / 1e9;
        if (t < best) best = t;
    }
    printf("read (cap_pcap, mmap, best of 3): %llu records in %.4f s (%.0f MB/s, %.2f Mrecords/s) [checksum %llu]\n",
           (unsigned long long)n, best, mb / best, (double)n / best / 1e6, (unsigned long long)bytes);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "capinfos -c -M %s >/dev/null 2>&1", path);
    best = 1e9;
    for (int run = 0; run < 3; run++) {
        t0 = avb_now_ns();
        if (system(cmd) != 0) { printf("peer: capinfos not available\n"); best = 0; break; }
        double t = (double)(avb_now_ns() - t0) / 1e9;
        if (t < best) best = t;
    }
    if (best > 0) printf("peer (capinfos -c, best of 3, includes process start): %.4f s (%.0f MB/s)\n", best, mb / best);
    remove(path);
    return 0;
}
