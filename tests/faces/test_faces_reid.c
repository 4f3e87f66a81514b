/* SPDX-License-Identifier: Apache-2.0 */
/* test_faces_reid.c — re-identification by appearance (track.h: the signature) on the synthetic
 * four-person Kinect scene as the loop sees it (build/test-data/track/scene4-dump), scripted in
 * the test: the bottom-left person is hidden all along (backdrop colour, wall depth); the
 * bottom-right person leaves at frame LEAVE (hidden), and from frame BACK stands in the
 * bottom-left place instead (the bottom-right quarter's colour and depth copied 320 px to the left,
 * about 7 box sides from where it was lost: the place rule cannot match it). The person gets its
 * id back; the whole run uses 3 ids. Control: with re-identification off (reid_ms = 0) the
 * returning person gets a new id, so the check can fail. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "../support/test.h"
#include "dump_seq.h"
#include "core/arena.h"
#include "faces/faces.h"
#include "../support/faces_fixture.h"
#include "preprocess/preprocess.h"

#ifndef FACES_BUILD_DIR
#define FACES_BUILD_DIR "build"
#endif
#define W DS_W
#define H DS_H
#define LEAVE 40
#define BACK 80

static uint8_t rgb[W * H * 3], luma[W * H], avg[W * H];
static uint16_t depth_mm[W * H];
static struct ds_seq seq;
static struct faces_out fo;

static void hide(int x0, int y0, int x1, int y1)
{
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            uint8_t *p = rgb + ((size_t)y * W + x) * 3;
            p[0] = 78; p[1] = 84; p[2] = 92;
            if (depth_mm[(size_t)y * W + x]) depth_mm[(size_t)y * W + x] = 2600;
        }
}

/* frame `video` of the script: who is where */
static void script(int video)
{
    if (video >= BACK) /* the bottom-right person, now in the bottom-left place */
        for (int y = H / 2; y < H; y++) {
            memcpy(rgb + ((size_t)y * W) * 3, rgb + ((size_t)y * W + W / 2) * 3, (size_t)W / 2 * 3);
            memcpy(depth_mm + (size_t)y * W, depth_mm + (size_t)y * W + W / 2, (size_t)W / 2 * 2);
        }
    else hide(0, H / 2, W / 2, H);              /* the bottom-left person is not there */
    if (video >= LEAVE) hide(W / 2, H / 2, W, H); /* the bottom-right place is empty from LEAVE on */
}

struct run { uint32_t ids[32]; int n_ids; uint32_t before, after; int after_frame; uint32_t reids; };

static int run_script(int reid_ms, struct run *rs)
{
    memset(rs, 0, sizeof *rs);
    struct faces_settings s;
    tfx_faces_settings(&s, FACES_DET_HAAR, FACES_BUILD_DIR);
    s.reid_ms = reid_ms;
    void *mem;
    struct avb_arena a;
    struct faces *f;
    if (tfx_faces_open(&s, W, H, "reid test", &a, &mem, &f)) { free(mem); return -1; }
    int have = 0, video = 0;
    for (int i = 0; i < seq.n; i++) {
        if (ds_entry(&seq, i, rgb, depth_mm, &have) <= 0) continue;
        script(video);
        pre_rgb_to_luma(rgb, luma, W * H);
        pre_rgb_to_avg(rgb, avg, W * H);
        const struct avb_grey gl = { luma, W, H, W }, ga = { avg, W, H, W };
        const struct avb_depth dv = { have ? depth_mm : NULL, W, H, W };
        int n = faces_frame(f, &gl, &ga, &dv, (uint64_t)video * 33333333ull, &fo);
        for (int k = 0; k < n; k++) {
            const struct faces_face *o = &fo.face[k];
            int known = 0;
            for (int j = 0; j < rs->n_ids; j++) known |= rs->ids[j] == o->id;
            if (!known && rs->n_ids < 32) rs->ids[rs->n_ids++] = o->id;
            if (o->state != TRK_ACTIVE) continue;
            int cx = (o->box.left + o->box.right) / 2, cy = (o->box.top + o->box.bottom) / 2;
            if (video < LEAVE && cx >= W / 2 && cy >= H / 2) rs->before = o->id;
            if (video >= BACK && cx < W / 2 && cy >= H / 2 && !rs->after) { rs->after = o->id; rs->after_frame = video; }
        }
        video++;
    }
    rs->reids = faces_reid_count(f);
    free(mem);
    return video;
}

TEST(leaving_and_returning_elsewhere_keeps_the_id)
{
    char dir[600];
    snprintf(dir, sizeof dir, "%s/test-data/track/scene4-dump", FACES_BUILD_DIR);
    if (ds_open(&seq, dir)) SKIP("build/test-data/track/scene4-dump absent (make test makes it)");
    struct run on, off;
    int frames = run_script(2000, &on);
    CHECK(frames >= 140);
    CHECK_EQ_INT(run_script(0, &off), frames);
    NOTE("three people, the bottom-right one leaves at frame %d and comes back in the bottom-left place at frame %d "
         "(%d frames, %.1f s away, 320 px to the left): re-identification on: id %u before, id %u after (tracked again at "
         "frame %d), %d ids in all, %u re-identifications | off: id %u before, %u after, %d ids",
         LEAVE, BACK, BACK - LEAVE, (BACK - LEAVE) / 30.0, on.before, on.after, on.after_frame, on.n_ids, on.reids, off.before,
         off.after, off.n_ids);
    CHECK(on.before != 0 && on.after_frame >= BACK && on.after_frame <= BACK + 3);
    CHECK_EQ_INT(on.after, on.before);
    CHECK_EQ_INT(on.n_ids, 3);
    CHECK(off.after != 0 && off.after != off.before); /* the control: without it the id is new */
    CHECK_EQ_INT(off.n_ids, 4);
}

int main(void)
{
    RUN(leaving_and_returning_elsewhere_keeps_the_id);
    return test_summary();
}
