/* SPDX-License-Identifier: Apache-2.0 */
/* trk_oracle.h — the reader of the landmark reference that tests/track/trk_clip_oracle.cpp writes
 * (dlib's HOG detection and 68-point fit on every frame of a clip), shared by the clip tests.
 *
 * The text, one token stream:  frame F faces N  then N times  box X Y W H pts x0 y0 ... x67 y67
 * (faces largest first). trk_oracle_read calls on_frame(ctx, F) at every frame header and
 * on_face(ctx, F, face) for each face, for frames 0 <= F < max_frames only; it stops at the
 * first token it does not know. Returns the number of frames (the last F + 1), -ENOENT when the
 * file cannot be opened, -EINVAL on a cut-off point list. Header only. */
#ifndef TESTS_TRK_ORACLE_H
#define TESTS_TRK_ORACLE_H
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include "landmarks/landmarks.h"

/* The build folder (models, cached references) and the dlib model the oracle fits with; the
 * track tests' module.mk passes both. */
#ifndef TRK_BUILD_DIR
#define TRK_BUILD_DIR "build"
#endif
#ifndef TRK_LM_DAT
#define TRK_LM_DAT "/usr/share/dlib/shape_predictor_68_face_landmarks.dat"
#endif

struct trk_ref_face { int box[4]; float pts[LM_POINTS][2]; };

static inline int trk_oracle_read(const char *path, int max_frames, void (*on_frame)(void *ctx, int frame),
                                  void (*on_face)(void *ctx, int frame, const struct trk_ref_face *face), void *ctx)
{
    FILE *fp = fopen(path, "r");
    if (!fp) return -ENOENT;
    int fr = -1, n = 0, got = 0;
    char tag[16];
    while (fscanf(fp, "%15s", tag) == 1) {
        if (!strcmp(tag, "frame")) {
            if (fscanf(fp, "%d faces %d", &fr, &n) != 2) break;
            if (fr >= 0 && fr < max_frames) { on_frame(ctx, fr); got = fr + 1; }
        } else if (!strcmp(tag, "box")) {
            struct trk_ref_face rf;
            if (fscanf(fp, "%d %d %d %d pts", &rf.box[0], &rf.box[1], &rf.box[2], &rf.box[3]) != 4) break;
            for (int k = 0; k < LM_POINTS; k++)
                if (fscanf(fp, "%f %f", &rf.pts[k][0], &rf.pts[k][1]) != 2) { fclose(fp); return -EINVAL; }
            if (fr >= 0 && fr < max_frames) on_face(ctx, fr, &rf);
        } else break;
    }
    fclose(fp);
    return got;
}
#endif
