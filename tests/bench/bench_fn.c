/* SPDX-License-Identifier: Apache-2.0 */
/* bench_fn.c — the peer's side of bench_decode: Debian's libfreenect 0.5.3 over the same shim and
 * capture, its public API only, counting frames delivered by freenect_process_events.
 *   bench_fn FRAMES raw|full   (raw: DEPTH_11BIT + VIDEO_BAYER; full: DEPTH_REGISTERED + VIDEO_RGB)
 * Run as: AVATARBOX_REPLAY=CAPTURE AVATARBOX_REPLAY_SPEED=0 LD_PRELOAD=build/libusb-replay.so bench_fn ...
 * Prints frames, seconds, frames_per_s, cpu_s like bench_decode. */
#include <libfreenect.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

static long frames;
static double t0, c0;
static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec / 1e9;
}
static double cpu(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
}
static void first(void) { if (!frames) { t0 = now(); c0 = cpu(); } frames++; }
static void on_depth(freenect_device *d, void *p, uint32_t ts) { (void)d; (void)p; (void)ts; first(); }
static void on_video(freenect_device *d, void *p, uint32_t ts) { (void)d; (void)p; (void)ts; first(); }

int main(int argc, char **argv)
{
    if (argc != 3) { fprintf(stderr, "usage: bench_fn FRAMES raw|full\n"); return 2; }
    long want = strtol(argv[1], NULL, 10);
    int full = !strcmp(argv[2], "full");
    freenect_context *ctx;
    freenect_device *dev;
    if (freenect_init(&ctx, NULL) < 0) return 1;
    freenect_set_log_level(ctx, FREENECT_LOG_ERROR);
    freenect_select_subdevices(ctx, FREENECT_DEVICE_CAMERA);
    if (freenect_open_device(ctx, &dev, 0) < 0) { fprintf(stderr, "bench_fn: no device\n"); return 1; }
    freenect_set_depth_mode(dev, freenect_find_depth_mode(FREENECT_RESOLUTION_MEDIUM,
                                                          full ? FREENECT_DEPTH_REGISTERED : FREENECT_DEPTH_11BIT));
    freenect_set_video_mode(dev, freenect_find_video_mode(FREENECT_RESOLUTION_MEDIUM,
                                                          full ? FREENECT_VIDEO_RGB : FREENECT_VIDEO_BAYER));
    freenect_set_depth_callback(dev, on_depth);
    freenect_set_video_callback(dev, on_video);
    freenect_start_depth(dev);
    freenect_start_video(dev);
    struct timeval tv = { 0, 100000 };
    double last = now();
    long seen = 0;
    while (frames < want && now() - last < 2.0) {
        if (freenect_process_events_timeout(ctx, &tv) < 0) break;
        if (frames != seen) { seen = frames; last = now(); }
    }
    double secs = now() - t0, c = cpu() - c0;
    freenect_stop_depth(dev);
    freenect_stop_video(dev);
    freenect_close_device(dev);
    freenect_shutdown(ctx);
    printf("frames %ld\nseconds %.3f\nframes_per_s %.1f\ncpu_s %.3f\n", frames, secs, frames / secs, c);
    return 0;
}
