/* SPDX-License-Identifier: Apache-2.0 */
/* soak.c — `make soak`: the appliance loop on SOAK_FRAMES depth frames (default 108,000: one hour
 * at 30 fps) replayed as fast as the loop takes them (AVATARBOX_REPLAY_SPEED=0, looping over a
 * 300-frame capture with injected packet faults: loss, bad magic, truncation, sequence jumps), the
 * face and blend stages on. It reports:
 *   RSS over time (sampled every SOAK_RSS_EVERY frames from /proc/self/statm, no stdio in the loop),
 *   heap allocations after init (tests/support/alloc_count.c, armed from the 30th frame to the end),
 *   frames in (recorded frames replayed) and out (delivered to the stages), damaged, dropped,
 *   latency from "last packet handled by the driver" to "frame delivered": p50 / p99 / max,
 * and fails when RSS grows, anything is allocated, or a frame is lost that the faults do not
 * explain (the faults are packet-level with kinect.damaged_frames = mark: every frame is delivered,
 * the damaged ones marked). USB events are handled between frames (app.fifo), so no frame is
 * skipped for being behind: every loss would be a bug. */
#include "../support/test.h"
#include "../support/alloc_count.h"
#include "../support/replay_fixture.h"
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <unistd.h>
#include "app/appliance.h"
#include "app/replay_exec.h"
#include "core/clock.h"

#define CAPTURE "build/test-data/soak-300.pcap"
#define CAPTURE_FRAMES 300
#define RSS_SAMPLES 256
#define LAT_BUCKET_US 10
#define LAT_BUCKETS 20000 /* 0 .. 200 ms in 10 us steps, the last bucket open-ended */

/* Frame identity: index in the capture from the device timestamp (docs/capture-format.md: depth
 * frame f starts at T0 + 2,002,155 f ticks, video at T0 + 2,000,287.5 f), relative to the first
 * frame delivered on that stream (frame 0 of the first replay). */
static const double period_ticks[2] = { 2002155.0, 2000287.5 };

struct soak {
    uint32_t ts0[2];
    int have_ts0[2];
    uint32_t delivered[2][CAPTURE_FRAMES];
    uint8_t faulted[2][CAPTURE_FRAMES];  /* the sidecar lists a fault in this frame */
    uint32_t frames, depth, video, damaged_depth;
    uint32_t arm_at, rss_every;
    uint64_t t0_ns;
    long rss_kb[RSS_SAMPLES];
    uint32_t rss_at[RSS_SAMPLES];
    double rss_t[RSS_SAMPLES];
    int n_rss;
    uint32_t lat[LAT_BUCKETS];
    uint64_t lat_max_ns;
    long allocations;
    struct alloc_counts counts;
};
static struct soak S;

/* RSS in kB from /proc/self/statm (second field, pages), with plain system calls. */
static long rss_kb(void)
{
    char b[128];
    int fd = open("/proc/self/statm", O_RDONLY | O_CLOEXEC);
    if (fd < 0) return -1;
    ssize_t n = read(fd, b, sizeof b - 1);
    close(fd);
    if (n <= 0) return -1;
    b[n] = 0;
    char *p = b;
    while (*p && *p != ' ') p++;
    return strtol(p, NULL, 10) * (sysconf(_SC_PAGESIZE) / 1024);
}

static void sample_rss(void)
{
    if (S.n_rss >= RSS_SAMPLES) return;
    S.rss_kb[S.n_rss] = rss_kb();
    S.rss_at[S.n_rss] = S.depth;
    S.rss_t[S.n_rss] = (double)(avb_now_ns() - S.t0_ns) / 1e9;
    S.n_rss++;
}

static void note_frame(int st, const struct kin_frame *f)
{
    if (!S.have_ts0[st]) { S.ts0[st] = f->info->timestamp; S.have_ts0[st] = 1; }
    uint32_t dt = f->info->timestamp - S.ts0[st];
    uint32_t idx = (uint32_t)((double)dt / period_ticks[st] + 0.5) % CAPTURE_FRAMES;
    S.delivered[st][idx]++;
}

/* The sidecar of the capture (before the counted window: stdio allocates). */
static int read_faults(const char *cap)
{
    char path[PATH_MAX + 8], line[256], kind[32];
    snprintf(path, sizeof path, "%s.faults", cap);
    FILE *f = fopen(path, "r");
    if (!f) return -errno;
    unsigned ep, frame;
    int n = 0;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "%31s %x %u", kind, &ep, &frame) == 3 && frame < CAPTURE_FRAMES) {
            S.faulted[ep == 0x82 ? 0 : 1][frame] = 1;
            n++;
        }
    fclose(f);
    return n;
}

static void on_depth(void *ctx, const struct kin_frame *f, const struct pre_depth *d)
{
    (void)ctx; (void)d;
    uint64_t lat = avb_now_ns() - f->info->t_ready_ns;
    uint64_t b = lat / 1000 / LAT_BUCKET_US;
    S.lat[b < LAT_BUCKETS ? b : LAT_BUCKETS - 1]++;
    if (lat > S.lat_max_ns) S.lat_max_ns = lat;
    S.depth++;
    note_frame(0, f);
    if (f->info->damaged) S.damaged_depth++;
    if (S.depth == S.arm_at) { sample_rss(); alloc_count_arm(); }
    else if (S.depth % S.rss_every == 0) sample_rss();
}

static void on_video(void *ctx, const struct kin_frame *f, const struct pre_video *v)
{
    (void)ctx; (void)v;
    S.video++;
    note_frame(1, f);
}

static double lat_quantile_ms(double q)
{
    uint64_t n = 0, want;
    for (int i = 0; i < LAT_BUCKETS; i++) n += S.lat[i];
    want = (uint64_t)(q * (double)n);
    uint64_t c = 0;
    for (int i = 0; i < LAT_BUCKETS; i++) {
        c += S.lat[i];
        if (c > want) return (i + 1) * LAT_BUCKET_US / 1000.0; /* the bucket's upper edge */
    }
    return S.lat_max_ns / 1e6;
}

static struct avb_app app;

TEST(soak)
{
    const char *e = getenv("SOAK_FRAMES");
    S.frames = e ? (uint32_t)strtoul(e, NULL, 10) : 108000;
    S.arm_at = 30;
    S.rss_every = S.frames / 100 ? S.frames / 100 : 1;
    static struct avb_settings s;
    if (avb_settings_load(&s, NULL)) { CHECK(0); return; }
    s.run.max_frames = (int)S.frames;
    s.run.stats_interval_ms = 60000; /* the statistics line runs inside the window too */
    s.run.idle_timeout_ms = 5000;
    s.kinect.led = AVB_LED_KEEP;
    s.kinect.damaged_frames = AVB_DAMAGED_MARK;
    const char *cap = getenv("AVATARBOX_REPLAY");
    int nf = read_faults(cap ? cap : CAPTURE);
    CHECK(nf > 0);
    struct avb_app_hooks hooks = { NULL, on_depth, on_video, NULL };
    S.t0_ns = avb_now_ns();
    int r = avb_app_open(&app, &s, NULL);
    app.fifo = 1;
    if (!r) r = avb_app_run(&app, &hooks, 1);
    alloc_count_disarm();
    alloc_count_get(&S.counts);
    S.allocations = alloc_count_allocations();
    sample_rss();
    double secs = (double)(avb_now_ns() - S.t0_ns) / 1e9;
    const struct kin_stream_stats *kd = &app.stats.kin[0], *kv = &app.stats.kin[1];
    CHECK_EQ_INT(r, 0);
    printf("# soak: %u depth + %u video frames out in %.0f s (%.0f depth frames/s), %.1f replays of %s\n",
           S.depth, S.video, secs, S.depth / secs, S.depth / (double)CAPTURE_FRAMES, CAPTURE);
    printf("# frames in (completed by the driver): depth %u, video %u; damaged (marked, delivered) depth %u video %u; "
           "dropped %u/%u, no slot %u/%u, stale %u/%u\n", kd->frames_complete + kd->frames_damaged,
           kv->frames_complete + kv->frames_damaged, kd->frames_damaged, kv->frames_damaged, kd->frames_dropped,
           kv->frames_dropped, kd->frames_no_slot, kv->frames_no_slot, kd->frames_stale, kv->frames_stale);
    printf("# packets: lost %u/%u, bad magic %u/%u, short %u/%u, resyncs %u/%u\n", kd->pkts_lost, kv->pkts_lost,
           kd->pkts_bad_magic, kv->pkts_bad_magic, kd->pkts_short, kv->pkts_short, kd->resyncs, kv->resyncs);
    printf("# latency (last packet handled -> frame delivered), depth: p50 %.2f ms, p99 %.2f ms, max %.2f ms\n",
           lat_quantile_ms(0.5), lat_quantile_ms(0.99), S.lat_max_ns / 1e6);
    printf("# heap after init (frames %u..%u): %ld allocations (malloc %ld calloc %ld realloc %ld memalign %ld), %ld frees\n",
           S.arm_at, S.depth, S.allocations, S.counts.malloc, S.counts.calloc, S.counts.realloc, S.counts.memalign,
           S.counts.free);
    printf("# RSS (kB) over time:");
    for (int i = 0; i < S.n_rss; i += (S.n_rss + 9) / 10) printf(" %.0fs:%ld", S.rss_t[i], S.rss_kb[i]);
    printf(" end:%ld\n", S.rss_kb[S.n_rss - 1]);
    long growth = S.rss_kb[S.n_rss - 1] - S.rss_kb[0];
    printf("# RSS from frame %u to the end: %+ld kB\n", S.arm_at, growth);
    CHECK(S.depth >= S.frames);
    CHECK(S.video + 2 >= S.depth);
    CHECK_EQ_INT(S.allocations, 0);
    CHECK(growth <= 256); /* flat: the arena is prefaulted at open */
    /* nothing skipped for being behind; every frame missing from a full replay has an injected fault */
    CHECK_EQ_INT(kd->frames_no_slot + kd->frames_stale + kv->frames_no_slot + kv->frames_stale, 0);
    CHECK(kd->pkts_lost + kd->pkts_bad_magic + kd->pkts_short > 0); /* the faults were there */
    static const char *const sname[2] = { "depth", "video" };
    for (int st = 0; st < 2; st++) {
        uint32_t full = (st ? S.video : S.depth) / CAPTURE_FRAMES, missing = 0, explained = 0, unexplained = 0;
        for (int i = 0; i < CAPTURE_FRAMES; i++) {
            if (S.delivered[st][i] >= full) continue;
            uint32_t m = full - S.delivered[st][i];
            missing += m;
            if (S.faulted[st][i]) explained += m;
            else { unexplained += m; if (unexplained <= 3) NOTE("%s frame %d: delivered %u times of %u, no fault injected", sname[st], i, S.delivered[st][i], full); }
        }
        printf("# %s: %u full replays; frames missing from them %u, each with an injected fault %u, unexplained %u\n",
               sname[st], full, missing, explained, unexplained);
        CHECK_EQ_INT(unexplained, 0);
    }
    avb_app_close(&app);
}

int main(int argc, char **argv)
{
    (void)argc;
    if (!avb_replay_active()) setenv("AVATARBOX_REPLAY_LOOP", "1", 1);
    if (test_replay_setup(getenv("SOAK_CAPTURE") ? getenv("SOAK_CAPTURE") : CAPTURE, "0", argv)) return 1;
    RUN(soak);
    return test_summary();
}
