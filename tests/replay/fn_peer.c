/* SPDX-License-Identifier: Apache-2.0 */
/* fn_peer.c — the libfreenect peer: streams a Kinect through Debian's libfreenect 0.5.3 (public API
 * only) and writes what it got as a fakenect-style directory, for differential tests of our driver.
 *
 *   fn_peer [-i INDEX | -s SERIAL] [-n FRAMES] [-d 11bit|mm|registered|none] [-v bayer|rgb|none]
 *           [-m] [-t SECONDS] OUTDIR
 *
 * OUTDIR/INDEX.txt lists the files in the order written (as fakenect-record does):
 *   d-WALL-TS.pgm  "P5 640 480 65535\n" + 640x480 uint16 host-endian (raw 11-bit, or mm)
 *   r-WALL-TS.ppm  "P6 640 480 255\n" + RGB24 (libfreenect's demosaic)       (-v rgb)
 *   b-WALL-TS.pgm  "P5 640 480 255\n" + the raw GRBG Bayer bytes              (-v bayer; fakenect
 *                  ignores the type 'b')
 *   a-WALL-TS.dump freenect_raw_tilt_state after the first frame (-m only)
 * WALL is gettimeofday with 6 decimals, TS the libfreenect frame timestamp. The first FRAMES frames
 * of each enabled stream are written; then the streams are stopped and the device closed.
 * Exit: 0 done; 1 setup error; 2 usage; 3 timeout (no frame for SECONDS); 4 device lost. Messages
 * go to stderr only. Works on a real Kinect or under build/libusb-replay.so. */
#include <errno.h>
#include <libfreenect.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

static const char *outdir;
static FILE *index_f;
static int n_frames = 10, got_depth, got_video, write_err;
static int want_depth = 1, want_video = 1;
static freenect_depth_format depth_fmt = FREENECT_DEPTH_11BIT;
static freenect_video_format video_fmt = FREENECT_VIDEO_BAYER;
static time_t last_frame;

static void usage(void)
{
    fprintf(stderr, "usage: fn_peer [-i INDEX | -s SERIAL] [-n FRAMES] [-d 11bit|mm|registered|none] "
                    "[-v bayer|rgb|none] [-m] [-t SECONDS] OUTDIR\n");
}

static void write_file(char type, const char *ext, uint32_t ts, const char *hdr, const void *data, size_t n)
{
    struct timeval tv;
    gettimeofday(&tv, NULL);
    char name[128], path[4096];
    snprintf(name, sizeof name, "%c-%f-%u.%s", type, (double)tv.tv_sec + tv.tv_usec / 1e6, ts, ext);
    snprintf(path, sizeof path, "%s/%s", outdir, name);
    FILE *f = fopen(path, "wb");
    if (!f) { fprintf(stderr, "fn_peer: cannot create %s: %s\n", path, strerror(errno)); write_err = 1; return; }
    size_t hl = strlen(hdr);
    if (fwrite(hdr, 1, hl, f) != hl || fwrite(data, 1, n, f) != n) write_err = 1;
    if (fclose(f) != 0) write_err = 1;
    if (write_err) fprintf(stderr, "fn_peer: write error on %s\n", path);
    fprintf(index_f, "%s\n", name);
    fflush(index_f);
}

static void on_depth(freenect_device *dev, void *data, uint32_t ts)
{
    (void)dev;
    last_frame = time(NULL);
    if (got_depth >= n_frames) return;
    got_depth++;
    write_file('d', "pgm", ts, "P5 640 480 65535\n", data, 640 * 480 * 2);
}

static void on_video(freenect_device *dev, void *data, uint32_t ts)
{
    (void)dev;
    last_frame = time(NULL);
    if (got_video >= n_frames) return;
    got_video++;
    if (video_fmt == FREENECT_VIDEO_RGB) write_file('r', "ppm", ts, "P6 640 480 255\n", data, 640 * 480 * 3);
    else write_file('b', "pgm", ts, "P5 640 480 255\n", data, 640 * 480);
}

int main(int argc, char **argv)
{
    int index = 0, motor = 0, timeout_s = 10, opt;
    const char *serial = NULL;
    while ((opt = getopt(argc, argv, "i:s:n:d:v:mt:h")) != -1) {
        switch (opt) {
        case 'i': index = atoi(optarg); break;
        case 's': serial = optarg; break;
        case 'n': n_frames = atoi(optarg); break;
        case 'm': motor = 1; break;
        case 't': timeout_s = atoi(optarg); break;
        case 'd':
            if (!strcmp(optarg, "11bit")) depth_fmt = FREENECT_DEPTH_11BIT;
            else if (!strcmp(optarg, "mm")) depth_fmt = FREENECT_DEPTH_MM;
            else if (!strcmp(optarg, "registered")) depth_fmt = FREENECT_DEPTH_REGISTERED;
            else if (!strcmp(optarg, "none")) want_depth = 0;
            else { usage(); return 2; }
            break;
        case 'v':
            if (!strcmp(optarg, "bayer")) video_fmt = FREENECT_VIDEO_BAYER;
            else if (!strcmp(optarg, "rgb")) video_fmt = FREENECT_VIDEO_RGB;
            else if (!strcmp(optarg, "none")) want_video = 0;
            else { usage(); return 2; }
            break;
        default: usage(); return 2;
        }
    }
    if (optind + 1 != argc || n_frames < 1 || timeout_s < 1) { usage(); return 2; }
    outdir = argv[optind];
    if (mkdir(outdir, 0755) != 0 && errno != EEXIST) {
        fprintf(stderr, "fn_peer: cannot create %s: %s\n", outdir, strerror(errno));
        return 1;
    }
    char ipath[4096];
    snprintf(ipath, sizeof ipath, "%s/INDEX.txt", outdir);
    if (access(ipath, F_OK) == 0) { fprintf(stderr, "fn_peer: %s exists, refusing to overwrite\n", ipath); return 1; }

    freenect_context *ctx;
    if (freenect_init(&ctx, NULL) < 0) { fprintf(stderr, "fn_peer: freenect_init failed\n"); return 1; }
    freenect_set_log_level(ctx, FREENECT_LOG_ERROR);
    freenect_select_subdevices(ctx, (freenect_device_flags)(FREENECT_DEVICE_CAMERA | (motor ? FREENECT_DEVICE_MOTOR : 0)));
    freenect_device *dev;
    int r = serial ? freenect_open_device_by_camera_serial(ctx, &dev, serial) : freenect_open_device(ctx, &dev, index);
    if (r < 0) {
        char which[64];
        snprintf(which, sizeof which, "#%d", index);
        fprintf(stderr, "fn_peer: cannot open Kinect %s%s (%d devices)\n", serial ? "serial " : "",
                serial ? serial : which, freenect_num_devices(ctx));
        freenect_shutdown(ctx);
        return 1;
    }
    index_f = fopen(ipath, "w");
    if (!index_f) { fprintf(stderr, "fn_peer: cannot create %s: %s\n", ipath, strerror(errno)); return 1; }
    if (want_depth) {
        freenect_set_depth_callback(dev, on_depth);
        if (freenect_set_depth_mode(dev, freenect_find_depth_mode(FREENECT_RESOLUTION_MEDIUM, depth_fmt)) < 0 ||
            freenect_start_depth(dev) < 0) { fprintf(stderr, "fn_peer: cannot start depth\n"); return 1; }
    }
    if (want_video) {
        freenect_set_video_callback(dev, on_video);
        if (freenect_set_video_mode(dev, freenect_find_video_mode(FREENECT_RESOLUTION_MEDIUM, video_fmt)) < 0 ||
            freenect_start_video(dev) < 0) { fprintf(stderr, "fn_peer: cannot start video\n"); return 1; }
    }
    int rc = 0, wrote_tilt = 0;
    last_frame = time(NULL);
    while ((want_depth && got_depth < n_frames) || (want_video && got_video < n_frames)) {
        struct timeval tv = { 0, 200000 };
        if (freenect_process_events_timeout(ctx, &tv) < 0) { fprintf(stderr, "fn_peer: device lost\n"); rc = 4; break; }
        if (motor && !wrote_tilt && (got_depth || got_video) && freenect_update_tilt_state(dev) >= 0) {
            freenect_raw_tilt_state *st = freenect_get_tilt_state(dev);
            write_file('a', "dump", 0, "", st, sizeof *st);
            wrote_tilt = 1;
        }
        if (time(NULL) - last_frame > timeout_s) { rc = 3; break; }
    }
    if (rc) fprintf(stderr, "fn_peer: %s after %d/%d depth and %d/%d video frames\n",
                    rc == 3 ? "timeout" : "stopped", got_depth, want_depth ? n_frames : 0, got_video,
                    want_video ? n_frames : 0);
    if (rc != 4) {
        if (want_depth) freenect_stop_depth(dev);
        if (want_video) freenect_stop_video(dev);
    }
    freenect_close_device(dev);
    freenect_shutdown(ctx);
    if (fclose(index_f) != 0) write_err = 1;
    return rc ? rc : write_err ? 1 : 0;
}
