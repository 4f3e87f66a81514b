/* SPDX-License-Identifier: Apache-2.0 */
/* faces_cfg.c — the [faces] section schema (its own file so the settings tests link it alone). */
#include "faces/faces.h"

#define FS struct faces_settings
static const char *const faces_detectors[] = { "auto", "hog", "haar", NULL };
static const int faces_detector_ids[] = { FACES_DET_AUTO, FACES_DET_HOG, FACES_DET_HAAR };
const struct avb_cfg_key faces_cfg_keys[] = {
    AVB_CFG_BOOL(FS, enabled, "true", "run the face stages (detection, landmarks, tracking, pose) on every video frame"),
    AVB_CFG_INT(FS, max_faces, 1, TRK_MAX_FACES, "4", "faces tracked at once (the compile-time maximum is TRK_MAX_FACES = 4)"),
    AVB_CFG_INT(FS, detect_budget, 0, 10000000, "20000", "detector windows evaluated per frame while looking for new faces; 0 = a whole sweep every frame"),
    AVB_CFG_BOOL(FS, depth_gating, "true", "with depth, search only window sizes and places where a head-sized foreground object is"),
    AVB_CFG_STRING(FS, models, "", "folder of the converted models lm68.bin, face_hog.bin and face_cascade.bin; empty = models/ of $AVATARBOX_DATA_DIR, of the install (share/avatarbox) or of the checkout's build (docs/install.md)"),
    AVB_CFG_INT(FS, reanchor_frames, 0, 1000, "10", "every N frames one track's landmarks are compared with a fresh detection's fit around it and replaced when they drifted; 0 = never"),
    AVB_CFG_INT(FS, reid_ms, 0, 60000, "2000", "a face lost for at most this long and found again where it was lost, at its size and distance, gets its old id back; 0 = never"),
    AVB_CFG_INT(FS, hog_upsample, 0, 1, "0", "HOG detector: 1 = search the image upsampled once too (faces down to about 40 px, about 3x the work)"),
    AVB_CFG_ENUM(FS, detector, faces_detectors, faces_detector_ids, "auto", "face detector: hog (dlib's HOG detector, fixed point; its box is the landmark model's box; a whole pyramid per detection, no budget or depth gating), haar (the Haar cascade: detect_budget and depth_gating apply, box mapped to dlib's convention), auto (hog for photographs and video files, haar for the Kinect loop)"),
    { 0 },
};
#undef FS
