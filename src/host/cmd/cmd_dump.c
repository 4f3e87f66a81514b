/* SPDX-License-Identifier: Apache-2.0 */
/* cmd_dump.c — `avatarbox dump CAPTURE OUTDIR [--raw] [--frames N] [--drop]`: decodes a capture
 * through the real driver over the replay shim into a fakenect-compatible directory:
 *   INDEX.txt      the files in the order written (fakenect's reader needs nothing else)
 *   d-WALL-TS.pgm  "P5 640 480 65535\n" + 640x480 uint16 host-endian raw 11-bit depth (2047 = none);
 *                  with --depth mm / registered: millimetres (0 = none), like FREENECT_DEPTH_MM / _REGISTERED
 *   r-WALL-TS.ppm  "P6 640 480 255\n" + RGB24 (the driver's bilinear demosaic)
 *   b-WALL-TS.pgm  "P5 640 480 255\n" + the raw GRBG Bayer bytes (--raw; fakenect skips type 'b')
 *   damage.txt     one line per delivered frame: stream, device timestamp, damaged packets and rows
 *                  (the damaged row numbers as ranges), then the driver's counters per stream.
 * Damaged frames are delivered and marked (kinect.damaged_frames=mark) unless --drop is given; their
 * lost spans read as "no reading" (depth 2047, Bayer 0), never as bytes of an earlier frame.
 * The replay runs as fast as the driver takes packets (AVATARBOX_REPLAY_SPEED=0 unless set). */
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/time.h>
#include "app/appliance.h"
#include "app/commands.h"
#include "app/replay_exec.h"
#include "core/log.h"
#include "core/sig.h"

struct dump_ctx {
    const char *dir;
    FILE *index, *damage;
    int raw;
    int depth_kind; /* 0 raw 11-bit, 1 mm, 2 mm registered onto the RGB image */
    int err;
    uint32_t n[2];
};

static void usage(FILE *f)
{
    fprintf(f, "usage: avatarbox dump CAPTURE OUTDIR [--raw] [--depth raw|mm|registered] [--frames N] [--drop]\n"
               "                      [--config FILE]\n"
               "  writes INDEX.txt, d-*.pgm (16-bit host-endian: raw 11-bit values, or mm, or mm registered\n"
               "  onto the RGB image), r-*.ppm (RGB), with --raw b-*.pgm (Bayer), and damage.txt;\n"
               "  --drop drops damaged frames instead of delivering them marked\n");
}

static void put_file(struct dump_ctx *c, char type, const char *ext, uint32_t ts, const char *hdr,
                     const void *data, size_t n)
{
    struct timeval tv;
    gettimeofday(&tv, NULL);
    char name[96], path[4200];
    snprintf(name, sizeof name, "%c-%f-%u.%s", type, (double)tv.tv_sec + tv.tv_usec / 1e6, ts, ext);
    snprintf(path, sizeof path, "%s/%s", c->dir, name);
    FILE *f = fopen(path, "wb");
    if (!f) {
        if (!c->err) LOG_E("dump", "%s: %s", path, strerror(errno));
        c->err = -errno;
        return;
    }
    size_t hl = strlen(hdr);
    int bad = fwrite(hdr, 1, hl, f) != hl || fwrite(data, 1, n, f) != n;
    if (fclose(f) != 0 || bad) {
        if (!c->err) LOG_E("dump", "%s: write error", path);
        c->err = -EIO;
        return;
    }
    fprintf(c->index, "%s\n", name);
}

static void put_damage(struct dump_ctx *c, const char *stream, const struct kin_frame *f)
{
    const struct kin_frame_info *i = f->info;
    fprintf(c->damage, "%s\t%u\t%u\t%u", stream, i->timestamp, i->damaged_pkts, i->damaged_rows);
    int first = 1;
    for (unsigned r = 0; r < f->mode->height; r++) {
        if (!kin_row_damaged(i, r)) continue;
        unsigned e = r;
        while (e + 1 < f->mode->height && kin_row_damaged(i, e + 1)) e++;
        fprintf(c->damage, "%s%u-%u", first ? "\t" : ",", r, e);
        first = 0;
        r = e;
    }
    fputc('\n', c->damage);
}

static void on_depth(void *ctx, const struct kin_frame *f, const struct pre_depth *d)
{
    struct dump_ctx *c = ctx;
    const uint16_t *px = c->depth_kind == 1 ? d->mm : c->depth_kind == 2 ? d->reg_mm : d->raw;
    if (!px) {
        if (!c->err) LOG_E("dump", "no calibration: cannot write millimetres");
        c->err = -EINVAL;
        return;
    }
    put_file(c, 'd', "pgm", d->timestamp, "P5 640 480 65535\n", px, PRE_W * PRE_H * 2);
    put_damage(c, "depth", f);
    c->n[0]++;
}

static void on_video(void *ctx, const struct kin_frame *f, const struct pre_video *v)
{
    struct dump_ctx *c = ctx;
    put_file(c, 'r', "ppm", v->timestamp, "P6 640 480 255\n", v->rgb, PRE_W * PRE_H * 3);
    if (c->raw) put_file(c, 'b', "pgm", v->timestamp, "P5 640 480 255\n", f->data, PRE_W * PRE_H);
    put_damage(c, "video", f);
    c->n[1]++;
}

static void put_counters(FILE *f, const char *name, const struct kin_stream_stats *s)
{
    fprintf(f, "# %s: packets ok %u lost %u bad_magic %u bad_flag %u short %u long %u truncated %u idle %u "
               "usb_err %u | frames complete %u damaged %u dropped %u no_slot %u stale %u | resyncs %u\n",
            name, s->pkts_ok, s->pkts_lost, s->pkts_bad_magic, s->pkts_bad_flag, s->pkts_short, s->pkts_long,
            s->pkts_truncated, s->pkts_idle, s->pkts_usb_err, s->frames_complete, s->frames_damaged,
            s->frames_dropped, s->frames_no_slot, s->frames_stale, s->resyncs);
}

int cmd_dump(int argc, char **argv)
{
    static const struct option opts[] = {
        { "raw", no_argument, NULL, 'r' }, { "frames", required_argument, NULL, 'n' },
        { "drop", no_argument, NULL, 'd' }, { "config", required_argument, NULL, 'c' },
        { "depth", required_argument, NULL, 'D' },
        { "help", no_argument, NULL, 'h' }, { 0 } };
    struct dump_ctx c = { 0 };
    const char *config = NULL, *frames = NULL;
    int drop = 0, opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "rn:dc:h", opts, NULL)) != -1) {
        switch (opt) {
        case 'r': c.raw = 1; break;
        case 'n': frames = optarg; break;
        case 'd': drop = 1; break;
        case 'c': config = optarg; break;
        case 'D':
            if (!strcmp(optarg, "raw") || !strcmp(optarg, "11bit")) c.depth_kind = 0;
            else if (!strcmp(optarg, "mm")) c.depth_kind = 1;
            else if (!strcmp(optarg, "registered")) c.depth_kind = 2;
            else { fprintf(stderr, "avatarbox dump: --depth: '%s' is not raw, mm or registered\n", optarg); return 2; }
            break;
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 2;
        }
    }
    if (argc - optind != 2) { usage(stderr); return 2; }
    const char *capture = argv[optind];
    c.dir = argv[optind + 1];
    static struct avb_settings s;
    if (avb_settings_load(&s, config)) return 1;
    char set[64];
    if (frames) {
        snprintf(set, sizeof set, "run.max_frames=%s", frames);
        if (avb_settings_set(&s, set)) return 2;
    }
    s.kinect.damaged_frames = drop ? AVB_DAMAGED_DROP : AVB_DAMAGED_MARK;
    s.kinect.led = AVB_LED_KEEP;
    s.run.stats_interval_ms = 0;
    if (s.run.idle_timeout_ms == 0 || s.run.idle_timeout_ms > 1000) s.run.idle_timeout_ms = 1000; /* replay at full speed */
    s.run.realtime = false;
    s.faces.enabled = false; /* frames only */
    avb_settings_apply_log(&s);
    if (avb_replay_exec(capture, "0", argv - 1) != 0) return 1;
    if (mkdir(c.dir, 0755) != 0 && errno != EEXIST) { LOG_E("dump", "%s: %s", c.dir, strerror(errno)); return 1; }
    char path[4200];
    snprintf(path, sizeof path, "%s/INDEX.txt", c.dir);
    struct stat st;
    if (stat(path, &st) == 0) { LOG_E("dump", "%s exists: refusing to overwrite an earlier dump", path); return 1; }
    c.index = fopen(path, "w");
    snprintf(path, sizeof path, "%s/damage.txt", c.dir);
    c.damage = fopen(path, "w");
    if (!c.index || !c.damage) { LOG_E("dump", "%s: %s", path, strerror(errno)); return 1; }
    fprintf(c.damage, "# stream\ttimestamp\tdamaged_packets\tdamaged_rows\trow ranges\n");
    if (avb_sig_install()) return 1;
    static struct avb_app app;
    struct avb_app_hooks hooks = { &c, on_depth, on_video, NULL };
    struct avb_app_io io = { .pre_outputs = PRE_OUT_RGB | (c.depth_kind == 0 ? PRE_OUT_RAW : c.depth_kind == 1 ? PRE_OUT_MM : 0) };
    int r = avb_app_open(&app, &s, &io);
    app.fifo = 1;
    if (!r) r = avb_app_run(&app, &hooks, 0);
    if (app.dev) {
        put_counters(c.damage, "depth", &app.stats.kin[0]);
        put_counters(c.damage, "video", &app.stats.kin[1]);
    }
    avb_app_close(&app);
    int bad = fclose(c.index) | fclose(c.damage);
    fprintf(stderr, "avatarbox dump: %u depth and %u video frames into %s%s\n", c.n[0], c.n[1], c.dir,
            r == -ENODEV ? " (the device left)" : "");
    return (r && r != -ENODEV) || c.err || bad ? 1 : 0;
}
