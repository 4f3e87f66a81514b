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
#include "core/log.h"
#include "core/sig.h"
#include "preview/pv_io.h"
#include "preview/pv_overlay.h"

static void usage(FILE *f)
{
    fprintf(f,
        "usage: avatarbox run [--config FILE] [--set SECTION.KEY=VALUE]... [--capture FILE | --kinect]\n"
        "                     [--input FILE_OR_DIR] [--frames N] [--overlay FILE.png]\n"
        "  --config FILE   settings (default $AVATARBOX_CONFIG or config/avatarbox.conf)\n"
        "  --set S.K=V     override one setting (repeatable), e.g. --set kinect.damaged_frames=mark\n"
        "  --capture FILE  replay this usbmon pcap capture (sets run.source=replay)\n"
        "  --kinect        use a real Kinect over libusb (run.source=kinect)\n"
        "  --input SRC     no Kinect: a video file, an image, a folder of images or /dev/videoN\n"
        "                  (RGB only: full detector search, pose by PnP)\n"
        "  --frames N      stop after N depth frames (run.max_frames)\n"
        "  --overlay F.png at the end, the last camera frame with each face's box, 68 points and pose axes\n"
        "Prints one statistics line per run.stats_interval_ms; stops on SIGINT/SIGTERM, at the end of\n"
        "a replay (run.idle_timeout_ms without a frame) or when the Kinect leaves.\n");
}

/* After the loop: the last video frame and the last face set (no per-frame cost). */
static void write_overlay(const struct avb_app *app, const char *path)
{
    if (!app->last) return;
    struct pv_image im = { PRE_W, PRE_H, PRE_W * 3, rn_images(app->rn)->video.rgb };
    struct pose_camera cam;
    pose_camera_kinect(&cam);
    pv_overlay_faces(&im, &app->last->faces, &cam);
    if (pv_png_write(path, &im) == 0) {
        char line[320];
        avb_app_format_faces(&app->last->faces, line, sizeof line);
        LOG_I("run", "overlay of the last frame (%s) -> %s", line, path);
    }
}

int cmd_run(int argc, char **argv)
{
    static const struct option opts[] = {
        { "config", required_argument, NULL, 'c' }, { "set", required_argument, NULL, 's' },
        { "capture", required_argument, NULL, 'p' }, { "kinect", no_argument, NULL, 'k' },
        { "frames", required_argument, NULL, 'n' }, { "overlay", required_argument, NULL, 'o' },
        { "input", required_argument, NULL, 'i' },
        { "help", no_argument, NULL, 'h' }, { 0 } };
    const char *config = avb_settings_default_path(), *overlay = NULL, *input = NULL;
    const char *sets[32];
    int nsets = 0, opt;
    char capture_set[AVB_RUN_PATH_MAX + 16] = "", frames_set[64] = "";
    int source = -1;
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
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 2;
        }
    }
    if (optind != argc) { usage(stderr); return 2; }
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
        return avb_run_input(&s, input, overlay) ? 1 : 0;
    }
    if (s.run.source == AVB_SOURCE_REPLAY && avb_replay_exec(s.run.capture, "1", argv - 1) != 0) return 1;
    if (avb_sig_install()) return 1;
    static struct avb_app app;
    int r = avb_app_open(&app, &s, NULL);
    if (!r) r = avb_app_run(&app, NULL, 1);
    if (overlay && app.stats.video_frames) write_overlay(&app, overlay);
    avb_app_close(&app);
    if (r && r != -ENODEV) return 1;
    return 0;
}
