/* SPDX-License-Identifier: Apache-2.0 */
/* cmd_run.c — `avatarbox run`: the appliance loop. With [run] source = replay (the default) the
 * process re-executes itself over the replay shim and the capture [run] capture; with source =
 * kinect it talks to a real Kinect through libusb-1.0. */
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "app/appliance.h"
#include "app/commands.h"
#include "app/replay_exec.h"
#include "app/settings.h"
#include "core/bytes.h"
#include "core/clock.h"
#include "core/log.h"
#include "core/sig.h"
#include "preview/pv_io.h"
#include "preview/pv_overlay.h"

static void usage(FILE *f)
{
    fprintf(f,
        "usage: avatarbox run [--config FILE] [--set SECTION.KEY=VALUE]... [--capture FILE | --kinect]\n"
        "                     [--input FILE_OR_DIR [--realtime]] [--frames N] [--overlay FILE.png] [--au-csv FILE.csv]\n"
        "  --config FILE   settings (default $AVATARBOX_CONFIG, /etc/avatarbox/avatarbox.conf installed,\n"
        "                  config/avatarbox.conf of the checkout, else the documented defaults)\n"
        "  --set S.K=V     override one setting (repeatable), e.g. --set kinect.damaged_frames=mark\n"
        "  --capture FILE  replay this usbmon pcap capture (sets run.source=replay)\n"
        "  --kinect        use a real Kinect over libusb (run.source=kinect)\n"
        "  --input SRC     no Kinect: a video file, an image, a folder of images or /dev/videoN\n"
        "                  (RGB only: full detector search, pose by PnP); a missing file or camera is\n"
        "                  reported as such (\"/dev/video0: no such device\")\n"
        "  --realtime      with --input VIDEO: play at the video's own rate (its frame timestamps or fps)\n"
        "                  instead of as fast as it decodes; frames more than one interval late are\n"
        "                  skipped, like a live camera (not run.realtime, the scheduling setting)\n"
        "  --frames N      stop after N depth frames (run.max_frames)\n"
        "  --overlay F.png at the end, the last camera frame with each face's box, 68 points and pose axes\n"
        "  --au-csv F.csv  one row per frame and face in OpenFace 2.0's FeatureExtraction layout (pose,\n"
        "                  68 points in px and mm, AU01_r..AU45_r on 0-5), then our L/R AU and ARKit weights\n"
        "  --serial DEV    display controller line (serial.port; docs/protocol.md), e.g. /dev/ttyUSB0\n"
        "  --vmc HOST[:PORT]  VMC (OSC/UDP) to an avatar app (udp.vmc; port 39539 by default)\n"
        "  --ifm HOST[:PORT]  iFacialMocap UDP text to an avatar app (udp.ifm; port 49983 by default)\n"
        "Prints one statistics line per run.stats_interval_ms and a total line at the end, whose rates are\n"
        "over the streaming time (first frame to last, named at its end: the idle wait of a replay and\n"
        "the start-up are left out); stops on SIGINT/SIGTERM, at the end of a replay\n"
        "(run.idle_timeout_ms without a frame) or when the Kinect leaves.\n"
        "Under systemd (Type=notify) it sends READY=1 at the first frame and WATCHDOG=1 while frames flow.\n"
        "Exit status: 0 stopped by SIGTERM/SIGINT, --frames reached or the replay ended; 1 failed to start\n"
        "or to run (a live Kinect that sent no frame for run.idle_timeout_ms too); 2 usage or settings\n"
        "error; 3 sensor lost (the Kinect left and was not back within kinect.reconnect_timeout_s; while\n"
        "it is away the box runs on, says \"sensor lost\" on every output and reopens it when it is back).\n");
}

/* The exit status for a supervisor (README, "Exit statuses"; board/common/avatarbox.service restarts
 * on any status but 0 and 2). */
#define RUN_EXIT_FAILED 1
#define RUN_EXIT_SENSOR_LOST 3
static int exit_status(const struct avb_app *app, const struct avb_settings *s, int r, const char **why)
{
    if (r == -ENODEV || (!r && app->end == AVB_END_GONE)) {
        *why = s->kinect.reconnect_timeout_s > 0 ? "sensor lost: the Kinect left and did not come back within "
                                                    "kinect.reconnect_timeout_s" : "sensor lost: the Kinect left";
        return RUN_EXIT_SENSOR_LOST;
    }
    if (r) { *why = "failed"; return RUN_EXIT_FAILED; }
    if (app->end == AVB_END_IDLE && s->run.source == AVB_SOURCE_KINECT) {
        *why = "failed: the Kinect stopped sending frames"; /* still there: a restart may bring it back */
        return RUN_EXIT_FAILED;
    }
    *why = app->end == AVB_END_IDLE ? "the replay ended" : app->end == AVB_END_FRAMES ? "frame count reached" : "stopped by a signal";
    return 0;
}

/* After the loop: the last video frame and the last face set (no per-frame cost). */
static void write_overlay(const struct avb_app *app, const char *path)
{
    if (!app->last) return;
    uint8_t *rgb = (uint8_t *)rn_video_rgb(app->rn);
    if (!rgb) return;
    struct pv_image im = { PRE_W, PRE_H, PRE_W * 3, rgb };
    struct pose_camera cam;
    pose_camera_kinect(&cam);
    pv_overlay_faces(&im, &app->last->faces, &cam);
    if (pv_png_write(path, &im) == 0) {
        char line[320];
        avb_app_format_faces(app->last, line, sizeof line);
        LOG_I("run", "overlay of the last frame (%s) -> %s", line, path);
    }
}

int cmd_run(int argc, char **argv)
{
    static const struct option opts[] = {
        { "config", required_argument, NULL, 'c' }, { "set", required_argument, NULL, 's' },
        { "capture", required_argument, NULL, 'p' }, { "kinect", no_argument, NULL, 'k' },
        { "frames", required_argument, NULL, 'n' }, { "overlay", required_argument, NULL, 'o' },
        { "input", required_argument, NULL, 'i' }, { "au-csv", required_argument, NULL, 'A' },
        { "realtime", no_argument, NULL, 'R' },
        { "serial", required_argument, NULL, 'S' }, { "vmc", required_argument, NULL, 'V' }, { "ifm", required_argument, NULL, 'F' },
        { "help", no_argument, NULL, 'h' }, { 0 } };
    if (!avb_replay_active()) { /* the start-up line counts from here, across the re-exec */
        char t0[32];
        snprintf(t0, sizeof t0, "%llu", (unsigned long long)avb_now_ns());
        setenv(AVB_T0_ENV, t0, 1);
    }
    const char *config = NULL, *overlay = NULL, *input = NULL, *au_csv = NULL;
    const char *sets[32];
    int nsets = 0, opt;
    char capture_set[AVB_RUN_PATH_MAX + 16] = "", frames_set[64] = "";
    int source = -1, pace = 0;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "c:s:p:kn:o:i:h", opts, NULL)) != -1) {
        switch (opt) {
        case 'c': config = optarg; break;
        case 's':
            if (nsets == (int)AVB_COUNTOF(sets)) { fprintf(stderr, "avatarbox run: too many --set\n"); return 2; }
            sets[nsets++] = optarg;
            break;
        case 'p':
            if (strlen(optarg) >= AVB_RUN_PATH_MAX) { /* never cut: the error names the limit */
                fprintf(stderr, "avatarbox run: --capture: the path has %zu characters, the limit is %d (run.capture)\n",
                        strlen(optarg), AVB_RUN_PATH_MAX - 1);
                return 2;
            }
            snprintf(capture_set, sizeof capture_set, "run.capture=%s", optarg);
            source = AVB_SOURCE_REPLAY;
            break;
        case 'k': source = AVB_SOURCE_KINECT; break;
        case 'n': snprintf(frames_set, sizeof frames_set, "run.max_frames=%s", optarg); break;
        case 'o': overlay = optarg; break;
        case 'i': input = optarg; break;
        case 'A': au_csv = optarg; break;
        case 'R': pace = 1; break;
        case 'S': case 'V': case 'F': {   /* output options are settings overrides */
            static char out_sets[3][320];
            int k = opt == 'S' ? 0 : opt == 'V' ? 1 : 2;
            snprintf(out_sets[k], sizeof out_sets[k], "%s=%s", k == 0 ? "serial.port" : k == 1 ? "udp.vmc" : "udp.ifm", optarg);
            if (nsets == (int)AVB_COUNTOF(sets)) { fprintf(stderr, "avatarbox run: too many --set\n"); return 2; }
            sets[nsets++] = out_sets[k];
            break;
        }
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 2;
        }
    }
    if (optind != argc) { usage(stderr); return 2; }
    if (!config) config = avb_settings_default_path(); /* NULL: none found, the defaults */
    if (pace && !input) {
        fprintf(stderr, "avatarbox run: --realtime goes with --input VIDEO (a Kinect and a replay run at the sensor's rate)\n");
        return 2;
    }
    static struct avb_settings s;
    if (avb_settings_load(&s, config)) return 1;
    for (int i = 0; i < nsets; i++)
        if (avb_settings_set(&s, sets[i])) return 2;
    if (capture_set[0] && avb_settings_set(&s, capture_set)) return 2;
    if (frames_set[0] && avb_settings_set(&s, frames_set)) return 2;
    if (source >= 0) s.run.source = source;
    avb_settings_apply_log(&s);
    if (input) {
        if (avb_sig_install()) return 1;
        return avb_run_input(&s, input, overlay, au_csv, pace) ? 1 : 0;
    }
    if (s.run.source == AVB_SOURCE_REPLAY && avb_replay_exec(s.run.capture, "1", argv - 1) != 0) return 1;
    if (avb_sig_install()) return 1;
    static struct avb_wd wd;
    if (avb_wd_open(&wd, &s.watchdog)) {
        avb_wd_stop(&wd, "failed: hardware watchdog");
        return RUN_EXIT_FAILED;
    }
    static struct avb_app app;
    /* RGB of the last frame only, for the overlay */
    struct avb_app_io io = { .au_csv = au_csv, .pre_outputs = overlay ? PRE_OUT_RGB_LAZY : 0 };
    int r = avb_app_open(&app, &s, &io);
    if (!r) {
        app.wd = &wd;
        r = avb_app_run(&app, NULL, 1);
    }
    if (overlay && app.stats.video_frames) write_overlay(&app, overlay);
    if (app.csv && avb_au_csv_close(app.csv) != 0 && !r) r = -EIO;
    app.csv = NULL;
    avb_app_close(&app);
    const char *why;
    int status = exit_status(&app, &s, r, &why);
    if (status) LOG_E("run", "exit status %d: %s", status, why);
    else LOG_I("run", "exit status 0: %s", why);
    avb_wd_stop(&wd, why);
    return status;
}
