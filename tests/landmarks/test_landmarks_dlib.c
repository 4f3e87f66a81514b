/* SPDX-License-Identifier: Apache-2.0 */
/* test_landmarks_dlib — our two ERT paths against dlib itself (lm_oracle: libdlib's deserialize and
 * shape_predictor on the same grey bytes and boxes), on ../shared/data/faces: 43 dlib-example faces
 * (XML boxes) + 5 LFPW faces (boxes derived from the human labels, see lm_testdata.h).
 * Checks: float path reproduces dlib's integer points exactly on >= 95% of faces; fixed path mean
 * deviation <= 0.1 px and <= 0.3% of the inter-ocular distance, max <= 2 px; NME vs the LFPW human
 * labels within 0.1% (float) and 0.05% (fixed; absolute, of the IOD) of dlib's own. Figures are printed as NOTE lines. */
#include "../support/test.h"
#include "lm_testdata.h"
#include "landmarks/lm_internal.h"
#include <errno.h>

static struct lmt_set set;
static int set_rc = 1;
static struct lm_model *ref_model, *fix_model;
static void *ref_mem, *fix_mem;
static struct lm_shape fixed_out[LMT_MAX_CASES], float_out[LMT_MAX_CASES];

static struct lm_model *load(const char *path, void **mem)
{
    size_t need;
    struct avb_arena a;
    struct lm_model *m = NULL;
    if (lm_model_arena_bytes(path, &need) != 0 || !(*mem = malloc(need)))
        return NULL;
    avb_arena_init(&a, "lm-test", *mem, need);
    if (lm_model_load(path, &a, &m) != 0)
        return NULL;
    avb_arena_seal(&a);
    return m;
}

/* Loads both blobs and the face set once (the dlib run takes ~1 s for its 100 MB model). */
static void need_set(void)
{
    if (set_rc == 1) {
        FILE *f1 = fopen(lmt_blob_path(), "rb"), *f2 = fopen(lmt_ref_path(), "rb");
        int present = f1 && f2;
        if (f1)
            fclose(f1);
        if (f2)
            fclose(f2);
        fix_model = present ? load(lmt_blob_path(), &fix_mem) : NULL;
        ref_model = present ? load(lmt_ref_path(), &ref_mem) : NULL;
        if (!present) {
            set_rc = -ENOENT;                     /* not built (make builds them): a skip */
            snprintf(set.why, sizeof set.why, "build/models/lm68.bin or lm68_ref.bin absent");
        } else if (!fix_model || !ref_model) {
            set_rc = -EBADMSG;                    /* present but refused by the loader: a failure */
            snprintf(set.why, sizeof set.why, "build/models/lm68.bin or lm68_ref.bin failed to load");
        } else {
            set_rc = lmt_load(&set, test_shared_data(), fix_model, 0);
        }
        for (int i = 0; set_rc == 0 && i < set.n; i++) {
            const struct lmt_image *im = &set.img[set.c[i].img];
            if (lm_fit_fixed(fix_model, &(struct avb_grey){ im->pix, im->w, im->h, im->w }, &set.c[i].box, &fixed_out[i]) ||
                lm_fit_float(ref_model, &(struct avb_grey){ im->pix, im->w, im->h, im->w }, &set.c[i].box, &float_out[i]))
                set_rc = -EIO;
        }
    }
    if (set_rc == -ENOENT)
        SKIP(set.why);
    CHECK_EQ_INT(set_rc, 0);
    if (set_rc)
        SKIP(set.why);
}

static double iod_of(const int p[LM_POINTS][2])
{
    return hypot(p[36][0] - p[45][0], p[36][1] - p[45][1]);
}

TEST(float_path_reproduces_dlib)
{
    need_set();
    int faces_exact = 0, pts_exact = 0, worst = 0, xml_pts = 0, xml_total = 0;
    for (int i = 0; i < set.n; i++) {
        int same = 0;
        for (int j = 0; j < LM_POINTS; j++) {
            int dx = abs(float_out[i].px[j].x - set.c[i].dlib[j][0]), dy = abs(float_out[i].px[j].y - set.c[i].dlib[j][1]);
            same += dx == 0 && dy == 0;
            worst = dx > worst ? dx : dy > worst ? dy : worst;
            if (set.c[i].has_xml) {
                xml_pts += set.c[i].xml[j][0] == set.c[i].dlib[j][0] && set.c[i].xml[j][1] == set.c[i].dlib[j][1];
                xml_total++;
            }
        }
        faces_exact += same == LM_POINTS;
        pts_exact += same;
        if (same != LM_POINTS)
            NOTE("face %d (%s): %d/68 points equal to dlib", i, set.img[set.c[i].img].name, same);
    }
    NOTE("float path: %d/%d faces exactly equal to dlib (%.1f%%), %d/%d points, worst %d px",
         faces_exact, set.n, 100.0 * faces_exact / set.n, pts_exact, set.n * LM_POINTS, worst);
    NOTE("(info) dlib now vs the points stored in dlib's example XML: %d/%d points equal", xml_pts, xml_total);
    CHECK(set.n == 48);
    CHECK(faces_exact * 100 >= 95 * set.n);
}

TEST(fixed_path_close_to_dlib)
{
    need_set();
    double sum = 0, sum_rel = 0, maxd = 0, sum_sub = 0, max_sub = 0;
    int n = 0, equal = 0;
    for (int i = 0; i < set.n; i++) {
        double iod = iod_of(set.c[i].dlib), face_max = 0, face_sum = 0;
        for (int j = 0; j < LM_POINTS; j++) {
            double d = hypot(fixed_out[i].px[j].x - set.c[i].dlib[j][0], fixed_out[i].px[j].y - set.c[i].dlib[j][1]);
            face_max = d > face_max ? d : face_max;
            face_sum += d;
        }
        if (face_max > 1.0)
            NOTE("face %d (%s, box %d px): fixed vs dlib mean %.3f px, max %.2f px", i, set.img[set.c[i].img].name,
                 set.c[i].box.right - set.c[i].box.left + 1, face_sum / LM_POINTS, face_max);
        for (int j = 0; j < LM_POINTS; j++) {
            double d = hypot(fixed_out[i].px[j].x - set.c[i].dlib[j][0], fixed_out[i].px[j].y - set.c[i].dlib[j][1]);
            /* sub-pixel: fixed Q8 against the float path's Q8 (dlib's own continuous value) */
            double ds = hypot(fixed_out[i].q8[j].x - float_out[i].q8[j].x,
                              fixed_out[i].q8[j].y - float_out[i].q8[j].y) / 256.0;
            sum += d;
            sum_rel += d / iod;
            maxd = d > maxd ? d : maxd;
            sum_sub += ds;
            max_sub = ds > max_sub ? ds : max_sub;
            equal += d == 0;
            n++;
        }
    }
    NOTE("fixed path vs dlib (integer points): mean %.4f px, mean %.4f%% of IOD, max %.2f px, %d/%d points equal",
         sum / n, 100 * sum_rel / n, maxd, equal, n);
    NOTE("fixed path vs float path (Q8, sub-pixel): mean %.4f px, max %.4f px", sum_sub / n, max_sub);
    CHECK(sum / n <= 0.1);
    CHECK(sum_rel / n <= 0.003);
    CHECK(maxd <= 2.0);
}

TEST(nme_vs_human_labels_matches_dlib)
{
    need_set();
    double nd = 0, nf = 0, nx = 0;
    int k = 0;
    for (int i = 0; i < set.n; i++) {
        if (!set.c[i].has_truth)
            continue;
        double pd[LM_POINTS][2], pf[LM_POINTS][2], px[LM_POINTS][2];
        for (int j = 0; j < LM_POINTS; j++) {
            pd[j][0] = set.c[i].dlib[j][0];
            pd[j][1] = set.c[i].dlib[j][1];
            pf[j][0] = float_out[i].px[j].x;
            pf[j][1] = float_out[i].px[j].y;
            px[j][0] = fixed_out[i].px[j].x;
            px[j][1] = fixed_out[i].px[j].y;
        }
        double a = lmt_nme(pd, set.c[i].truth), b = lmt_nme(pf, set.c[i].truth), c = lmt_nme(px, set.c[i].truth);
        NOTE("%s box (%d,%d)-(%d,%d): NME dlib %.3f%%, float %.3f%%, fixed %.3f%%", set.img[set.c[i].img].name,
             set.c[i].box.left, set.c[i].box.top, set.c[i].box.right, set.c[i].box.bottom, 100 * a, 100 * b, 100 * c);
        nd += a; nf += b; nx += c;
        k++;
    }
    CHECK_EQ_INT(k, 5);
    if (!k)
        return;
    nd /= k; nf /= k; nx /= k;
    NOTE("mean NME (inter-ocular, 5 LFPW faces): dlib %.3f%%, float %.3f%%, fixed %.3f%%", 100 * nd, 100 * nf, 100 * nx);
    CHECK(fabs(nf - nd) <= 0.001);
    CHECK(fabs(nx - nd) <= 0.0005);
    CHECK(nd < 0.05);                       /* sanity: dlib itself is ~2% on these training faces */
}

int main(void)
{
    RUN(float_path_reproduces_dlib);
    RUN(fixed_path_close_to_dlib);
    RUN(nme_vs_human_labels_matches_dlib);
    lmt_free(&set);
    free(ref_mem);
    free(fix_mem);
    return test_summary();
}
