/* run_input.c — `avatarbox run --input FILE_OR_DIR`: the face stages on ordinary video, images or a
 * webcam (src/input, OpenCV at the edge) instead of a Kinect: no depth, so the detector searches
 * fully and the pose comes from PnP. Frames are processed as fast as they decode (a webcam paces
 * itself). The decoder may allocate; the face stages do not (arena sealed before the first frame). */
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

int avb_run_input(const struct avb_settings *s, const char *spec, const char *overlay)
{
    if (!s->faces.enabled) { LOG_E(M, "--input needs the face stages (faces.enabled = true)"); return -EINVAL; }
    char path[FACES_MODELS_MAX + 16];
    size_t lm_bytes = 0;
    snprintf(path, sizeof path, "%s/lm68.bin", s->faces.models);
    int r = lm_model_arena_bytes(path, &lm_bytes);
    if (r) return r;
    size_t bytes = lm_bytes + (16u << 20);
    void *mem = malloc(bytes);
    if (!mem) return -ENOMEM;
    struct avb_arena a;
    avb_arena_init(&a, "input", mem, bytes);
    static struct faces_out fo;
    struct faces *f = NULL;
    uint8_t *rgb = AVB_ARENA_NEW(&a, uint8_t, PRE_W * PRE_H * 3, "input rgb");
    uint8_t *luma = AVB_ARENA_NEW(&a, uint8_t, PRE_W * PRE_H, "input luma");
    uint8_t *avg = AVB_ARENA_NEW(&a, uint8_t, PRE_W * PRE_H, "input avg");
    struct inp_source *src = NULL;
    if (!rgb || !luma || !avg) r = -ENOMEM;
    struct faces_settings fs = s->faces; /* photographs and video files: auto means the HOG detector */
    if (fs.detector == FACES_DET_AUTO) fs.detector = FACES_DET_HOG;
    if (!r) r = faces_init(&f, &fs, &a, PRE_W, PRE_H);
    if (!r) r = inp_open(spec, PRE_W, PRE_H, &src);
    if (r) { free(mem); return r; }
    avb_arena_seal(&a);
    uint64_t t0 = avb_now_ns(), t_next = t0 + (uint64_t)s->run.stats_interval_ms * 1000000ull, fsum = 0;
    uint32_t n = 0, n_prev = 0, with_face = 0, max_id = 0;
    double fps = 0;
    const char *name = NULL;
    while (!avb_sig_stop_requested() && (!s->run.max_frames || n < (uint32_t)s->run.max_frames)) {
        int got = inp_next(src, rgb, &name, &fps);
        if (got < 0) { r = got; break; }
        if (got == 0) break;
        pre_rgb_to_luma(rgb, luma, PRE_W * PRE_H);
        pre_rgb_to_avg(rgb, avg, PRE_W * PRE_H);
        uint64_t ts = avb_now_ns();
        /* image folders: every image is its own scene (no tracking across unrelated photos) */
        if (name) {
            faces_reset(f);
            faces_set_detect_budget(f, 0); /* one image, one chance: search it whole */
        }
        if (faces_frame(f, luma, avg, NULL, ts, &fo) < 0) continue;
        fsum += avb_now_ns() - ts;
        n++;
        if (fo.n) with_face++;
        for (int i = 0; i < fo.n; i++) if (fo.face[i].id > max_id) max_id = fo.face[i].id;
        uint64_t now = avb_now_ns();
        if (s->run.stats_interval_ms && now >= t_next) {
            char line[320];
            avb_app_format_faces(&fo, line, sizeof line);
            LOG_I(M, "t=%.1fs frames %u (%.1f/s) | %s%s%s", (now - t0) / 1e9, n,
                  (n - n_prev) * 1e9 / (double)(now - t_next + (uint64_t)s->run.stats_interval_ms * 1000000ull),
                  line, name ? " | " : "", name ? name : "");
            n_prev = n;
            t_next = now + (uint64_t)s->run.stats_interval_ms * 1000000ull;
        }
    }
    LOG_I(M, "total: %u frames from %s, a face in %u of them, %u track ids, face stages %.1f ms/frame (source %.1f fps)",
          n, spec, with_face, max_id, n ? fsum / 1e6 / n : 0.0, fps);
    if (overlay && n) {
        struct pv_image im = { PRE_W, PRE_H, PRE_W * 3, rgb };
        struct pose_camera cam;
        pose_camera_kinect(&cam);
        pv_overlay_faces(&im, &fo, &cam);
        if (pv_png_write(overlay, &im) == 0) LOG_I(M, "overlay of the last frame -> %s", overlay);
    }
    inp_close(src);
    free(mem);
    return r;
}
