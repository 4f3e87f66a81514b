/* SPDX-License-Identifier: Apache-2.0 */
/* bench_decode.c — decode throughput of our driver over the replay shim, and per-frame latency.
 *
 *   bench_decode CAPTURE FRAMES raw|full [KERNELS]
 * KERNELS: the decoder's kernel set (kin_decode_select: auto, the default; sse2; avx2), so one run
 * can compare the build's baseline kernels with the run-time AVX2 ones.
 * raw : depth unpacked to 16-bit values, Bayer handed over as it is (what libfreenect's
 *       FREENECT_DEPTH_11BIT + FREENECT_VIDEO_BAYER deliver); the depth stream is delivered unpacked
 *       (kin_settings.depth_u16: each packet unpacked as it arrives, as a raw-depth consumer runs
 *       it); BENCH_DEPTH_PACKED=1 takes the wire bytes and unpacks each frame with kin_depth_decode
 * full: the preprocess stage: depth -> registered mm; Bayer -> RGB and both greys
 *       (compare with libfreenect's FREENECT_DEPTH_REGISTERED + FREENECT_VIDEO_RGB)
 * Runs the USB events and the consumer on one thread (like libfreenect's process_events loop) with
 * the shim at AVATARBOX_REPLAY_SPEED=0, so the figure is decode work, not the recorded frame rate.
 * Prints "key value" lines: frames, seconds, frames_per_s, cpu_s, and the latency from frame ready
 * (end-of-frame packet handled by the state machine) to decoded, mean/p99/max in microseconds. */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include "app/replay_exec.h"
#include "core/arena.h"
#include "core/clock.h"
#include "core/log.h"
#include "kinect/kin_decode.h"
#include "kinect/kinect.h"
#include "preprocess/preprocess.h"

#define MAXLAT 8192
static uint32_t lat_us[MAXLAT];
static int nlat;
static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

static double cpu_seconds(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
}

int main(int argc, char **argv)
{
    if (argc != 4 && argc != 5) { fprintf(stderr, "usage: bench_decode CAPTURE FRAMES raw|full [KERNELS]\n"); return 2; }
    if (argc == 5 && kin_decode_select(argv[4])) {
        fprintf(stderr, "bench_decode: kernel set %s: not in this build or on this CPU\n", argv[4]);
        return 2;
    }
    int full = !strcmp(argv[3], "full");
    long want = strtol(argv[2], NULL, 10);
    if (!avb_replay_active()) {
        char lib[PATH_MAX];
        if (!realpath("build/libusb-replay.so", lib)) { fprintf(stderr, "bench_decode: build/libusb-replay.so missing\n"); return 1; }
        setenv("AVATARBOX_REPLAY_LIB", lib, 1);
        setenv("AVATARBOX_REPLAY_SPEED", "0", 1);
        avb_replay_exec(argv[1], "0", argv);
        return 1;
    }
    avb_log_set_level(AVB_LOG_WARN);
    size_t bytes = 48u << 20;
    void *mem = mmap(NULL, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_POPULATE, -1, 0);
    if (mem == MAP_FAILED) return 1;
    struct avb_arena a;
    avb_arena_init(&a, "bench", mem, bytes);
    struct usb_ctx *usb;
    struct kin_dev *dev;
    struct kin_settings ks;
    kin_settings_default(&ks);
    ks.damage_policy = KIN_DAMAGE_MARK;
    const char *packed_env = getenv("BENCH_DEPTH_PACKED");
    int packed = packed_env && *packed_env == '1';
    ks.depth_u16 = (uint8_t)(!full && !packed);
    if (usb_init(&usb) || kin_open(usb, NULL, 0, &ks, KIN_DEPTH_11BIT, KIN_VIDEO_BAYER, &a, &dev)) return 1;
    struct pre_ctx pre;
    uint16_t *raw = AVB_ARENA_NEW(&a, uint16_t, 640 * 480, "raw");
    if (!raw || pre_init(&pre, kin_registration(dev), PRE_OUT_RGB, &a)) return 1;
    if (kin_start_streams(dev)) return 1;
    long frames = 0, idle = 0;
    uint64_t t0 = 0;
    double c0 = 0;
    while (frames < want && idle < 200) {
        int r = kin_poll(dev, 10);
        if (r == -ENODEV) break;
        int got = 0;
        for (int s = 0; s < 2; s++) {
            struct kin_frame f;
            if (kin_frame_get(dev, s, &f)) continue;
            got = 1;
            if (!t0) { t0 = avb_now_ns(); c0 = cpu_seconds(); }
            if (full) {
                if (s == 0) pre_depth_frame(&pre, &f);
                else pre_video_frame(&pre, &f);
            } else if (s == 0 && !kin_frame_raw_u16(&f)) {
                kin_depth_decode(NULL, f.data, f.bytes, f.info, raw, NULL, NULL); /* the one-pass unpack */
            }
            uint64_t lat = avb_now_ns() - f.info->t_ready_ns;
            if (nlat < MAXLAT) lat_us[nlat++] = (uint32_t)(lat / 1000);
            kin_frame_release(dev, s, &f);
            frames++;
        }
        idle = got ? 0 : idle + 1;
    }
    double secs = (avb_now_ns() - t0) / 1e9, cpu = cpu_seconds() - c0;
    struct kin_stream_stats st[2];
    kin_stats(dev, 0, &st[0]);
    kin_stats(dev, 1, &st[1]);
    kin_stop_streams(dev);
    kin_close(dev);
    usb_exit(usb);
    qsort(lat_us, (size_t)nlat, sizeof lat_us[0], cmp_u32);
    double mean = 0;
    for (int i = 0; i < nlat; i++) mean += lat_us[i];
    mean = nlat ? mean / nlat : 0;
    printf("kernels %s\n", kin_decode_simd_name());
    printf("frames %ld\nseconds %.3f\nframes_per_s %.1f\ncpu_s %.3f\n", frames, secs, frames / secs, cpu);
    printf("latency_mean_us %.0f\nlatency_p99_us %u\nlatency_max_us %u\n", mean,
           nlat ? lat_us[(int)(nlat * 0.99)] : 0, nlat ? lat_us[nlat - 1] : 0);
    printf("stale %u\n", st[0].frames_stale + st[1].frames_stale);
    return 0;
}
