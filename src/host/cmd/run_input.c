/* SPDX-License-Identifier: Apache-2.0 */
/* run_input.c — `avatarbox run --input FILE_OR_DIR [--realtime]`: the face stages on ordinary video,
 * images or a webcam (src/host/input, OpenCV at the edge) instead of a Kinect, through the stage
 * runner: no depth, so the detector searches fully and the pose comes from PnP. Frames are
 * processed as fast as they decode (a webcam paces itself); a video file's frames carry the video's
 * time (the decoder's timestamp, or frame n at n / fps), a webcam's and images' the clock.
 * With `realtime`, a video file plays at its own rate: each frame waits for its time on the clock
 * (frame time - first frame time after the first frame), and a frame whose time has passed by more
 * than one frame interval is skipped ("skipped behind"), as the Kinect loop skips the frames it
 * is too late for. The decoder may allocate; the stages do not (arena sealed before the first frame). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "app/appliance.h"
#include "core/clock.h"
#include "core/log.h"
#include "core/sig.h"
#include "input/input.h"
#include "preview/pv_io.h"
#include "preview/pv_overlay.h"

#define M "run"

/* Waits until the monotonic deadline or a stop request (SIGINT/SIGTERM), in slices of at most
 * 50 ms so that a long gap in the video's timestamps never delays the stop. */
static void wait_until(uint64_t deadline)
{
    for (uint64_t now = avb_now_ns(); now < deadline && !avb_sig_stop_requested(); now = avb_now_ns())
        avb_sleep_until_ns(deadline - now > 50000000ull ? now + 50000000ull : deadline);
}

int avb_run_input(const struct avb_settings *s, const char *spec, const char *overlay, const char *au_csv, int realtime)
{
    if (!s->faces.enabled) { LOG_E(M, "--input needs the face stages (faces.enabled = true)"); return -EINVAL; }
    struct rn_config rc = { .faces = &s->faces, .au = &s->au, .blend = &s->blend, .w = PRE_W, .h = PRE_H };
    size_t bytes = 0;
    int r = rn_arena_bytes(&rc, &bytes);
    if (r) return r;
    bytes += (size_t)PRE_W * PRE_H * 3 + 4096 + (au_csv ? AVB_AU_CSV_ARENA_BYTES : 0);
    void *mem = malloc(bytes);
    if (!mem) return -ENOMEM;
    struct avb_arena a;
    avb_arena_init(&a, "input", mem, bytes);
    struct rn *rn = NULL;
    uint8_t *rgb = AVB_ARENA_NEW(&a, uint8_t, PRE_W * PRE_H * 3, "input rgb");
    struct inp_source *src = NULL;
    /* the input first: a missing file or camera is named before the models load */
    if (!rgb) r = -ENOMEM;
    if (!r) r = inp_open(spec, PRE_W, PRE_H, &src);
    if (!r) r = rn_open(&rc, &a, &rn);
    struct avb_au_csv *csv = NULL;
    if (!r && au_csv) r = avb_au_csv_open(au_csv, &a, &csv);
    if (r) { if (src) inp_close(src); free(mem); return r; }
    avb_arena_seal(&a);
    uint64_t t0 = avb_now_ns(), t_next = t0 + (uint64_t)s->run.stats_interval_ms * 1000000ull, fsum = 0;
    uint32_t n = 0, n_prev = 0, with_face = 0, max_id = 0, behind = 0;
    double fps = 0;
    int video_time = 0;
    int64_t tv_first_us = -1, tv_last_us = -1;  /* --realtime: the video's time of the first and last frame */
    uint64_t t_play0 = 0;                        /* the clock when the first frame was taken */
    const char *name = NULL;
    const struct rn_result *res = NULL;
    const struct avb_rgb view = { rgb, PRE_W, PRE_H, PRE_W * 3 };
    while (!avb_sig_stop_requested() && (!s->run.max_frames || n < (uint32_t)s->run.max_frames)) {
        int got = inp_next(src, rgb, &name, &fps);
        if (got < 0) { r = got; break; }
        if (got == 0) break;
        if (n == 0 && !behind) {
            video_time = !name && fps > 0 && strncmp(spec, "/dev/video", 10) != 0;
            if (realtime && inp_frame_time_us(src) < 0)
                LOG_W(M, "--realtime: %s has no frame times (images, a webcam, or a video without timestamps or frame "
                      "rate): frames are taken as they come", spec);
        }
        int64_t tv_us = realtime ? inp_frame_time_us(src) : -1;
        if (tv_us >= 0) {
            /* play at the video's own rate: wait for this frame's time, skip it when more than one
             * frame interval late */
            uint64_t now = avb_now_ns();
            if (tv_first_us < 0) { tv_first_us = tv_us; t_play0 = now; }
            tv_last_us = tv_us;
            uint64_t due = t_play0 + (uint64_t)(tv_us - tv_first_us) * 1000ull;
            uint64_t period_ns = fps > 0 ? (uint64_t)(1e9 / fps) : 33333333ull;
            if (now > due + period_ns) { behind++; continue; }
            wait_until(due);
            if (avb_sig_stop_requested()) break;
        }
        /* image folders: every image is its own scene (no tracking across unrelated photos), and
         * one image is one chance: searched whole */
        unsigned flags = name ? RN_SCENE_CUT | RN_FULL_SEARCH : 0;
        /* a video file is stamped with its own time (frame n at n / fps), so the AU engine's
         * filters and the CSV's timestamps follow the video, not how fast it decodes; webcams and
         * images keep the clock */
        uint64_t t_frame = tv_us >= 0 ? t0 + (uint64_t)(tv_us - tv_first_us) * 1000ull
                           : video_time ? t0 + (uint64_t)((double)n * 1e9 / fps + 0.5) : avb_now_ns();
        if (rn_image_frame(rn, &view, NULL, t_frame, flags, &res) < 0) continue;
        fsum += res->faces_ns;
        if (csv) avb_au_csv_result(csv, res);
        n++;
        if (res->faces.n) with_face++;
        for (int i = 0; i < res->faces.n; i++) if (res->faces.face[i].id > max_id) max_id = res->faces.face[i].id;
        uint64_t now = avb_now_ns();
        if (s->run.stats_interval_ms && now >= t_next) {
            char line[320];
            avb_app_format_faces(res, line, sizeof line);
            LOG_I(M, "t=%.1fs frames %u (%.1f/s) | %s%s%s", (now - t0) / 1e9, n,
                  (n - n_prev) * 1e9 / (double)(now - t_next + (uint64_t)s->run.stats_interval_ms * 1000000ull),
                  line, name ? " | " : "", name ? name : "");
            n_prev = n;
            t_next = now + (uint64_t)s->run.stats_interval_ms * 1000000ull;
        }
    }
    double secs = (avb_now_ns() - t0) / 1e9;
    LOG_I(M, "total: %u frames from %s, a face in %u of them, %u track ids, face stages %.1f ms/frame (source %.1f fps)",
          n, spec, with_face, max_id, n ? fsum / 1e6 / n : 0.0, fps);
    if (tv_first_us >= 0)
        LOG_I(M, "realtime: %.2f s of video played in %.2f s (%.1f frames/s), %u frame(s) skipped behind", (tv_last_us - tv_first_us) / 1e6,
              secs, secs > 0 ? n / secs : 0.0, behind);
    else
        LOG_I(M, "%u frames in %.2f s (%.1f frames/s, as fast as they decode%s)", n, secs, secs > 0 ? n / secs : 0.0,
              video_time ? "; --realtime plays the video at its own rate" : "");
    if (overlay && n && res) {
        struct pv_image im = { PRE_W, PRE_H, PRE_W * 3, rgb };
        struct pose_camera cam;
        pose_camera_kinect(&cam);
        pv_overlay_faces(&im, &res->faces, &cam);
        if (pv_png_write(overlay, &im) == 0) LOG_I(M, "overlay of the last frame -> %s", overlay);
    }
    inp_close(src);
    if (csv && avb_au_csv_close(csv) != 0 && !r) r = -EIO;
    free(mem);
    return r;
}
