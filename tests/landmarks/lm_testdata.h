/* SPDX-License-Identifier: Apache-2.0 */
/* lm_testdata.h — the face test set of the landmark tests and benchmark.
 * Sources (../shared/data/faces): dlib-examples/{training,testing}_with_face_landmarks.xml boxes
 * (dlib rectangles: right = left + width - 1) on their JPEGs, and lfpw-train/image_000N.png with human .pts
 * labels (1-based, shifted to 0-based) whose box is derived from the labels: the square box under
 * which the model's mean shape fits the 68 labels best in least squares (left, top, size), rounded.
 * Every image is decoded once by lm_oracle (OpenCV, IMREAD_GRAYSCALE) to a PGM under
 * build/test-data/landmarks/; our paths and dlib read those same grey bytes. */
#ifndef LM_TESTDATA_H
#define LM_TESTDATA_H
#include "landmarks/landmarks.h"

#define LMT_MAX_IMAGES 32
#define LMT_MAX_CASES 128

struct lmt_image { char name[64]; char pgm[600]; int w, h; uint8_t *pix; };
struct lmt_case {
    int img;                          /* index into images */
    struct lm_box box;
    int has_truth;                    /* LFPW: human labels */
    double truth[LM_POINTS][2];
    int has_xml;                      /* dlib-examples: the 68 points stored in the XML */
    int xml[LM_POINTS][2];
    int dlib[LM_POINTS][2];           /* dlib run now by lm_oracle on the same grey bytes and box */
};
struct lmt_set {
    struct lmt_image img[LMT_MAX_IMAGES];
    int nimg;
    struct lmt_case c[LMT_MAX_CASES];
    int n;
    double dlib_load_ms, dlib_us_pass, dlib_us_warm;   /* timing: see lm_oracle.cpp */
    char why[4096];                   /* reason when lmt_load fails (for SKIP) */
};

/* Paths: the model blobs and the dlib .dat as built by this tree. */
const char *lmt_blob_path(void);      /* build/models/lm68.bin */
const char *lmt_ref_path(void);       /* build/models/lm68_ref.bin */
const char *lmt_dat_path(void);
const char *lmt_oracle_path(void);

/* Builds the set from data (test_shared_data(), may be NULL) — decode, parse, derive the LFPW boxes
 * with the model's mean shape — and runs dlib on it (dlib_reps > 0: also times dlib). 0, or -ENOENT (shared data / oracle / .dat absent: s->why) or
 * another -errno (s->why). */
int lmt_load(struct lmt_set *s, const char *data, const struct lm_model *m, int dlib_reps);
void lmt_free(struct lmt_set *s);

/* Mean point error / outer inter-ocular distance (points 36, 45 of the reference). */
double lmt_nme(const double pts[LM_POINTS][2], const double ref[LM_POINTS][2]);
/* Reads a binary PGM (P5, maxval 255); returns malloc'ed pixels or NULL. */
uint8_t *lmt_read_pgm(const char *path, int *w, int *h);
#endif
