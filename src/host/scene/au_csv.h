/* SPDX-License-Identifier: Apache-2.0 */
/* au_csv.h — the tables the AU evaluator and plotter read (host tools: malloc, stdio).
 *
 * Two CSV files, header line first, fields separated by ',' with any spaces around them (OpenFace
 * writes ", "):
 *  - ground truth, written by avb-mkscene --script: frame (1-based), timestamp_s, one column per
 *    scripted basis target (weight, 0..1), yaw_deg, pitch_deg, roll_deg, x_0..x_67, y_0..y_67;
 *  - an estimate in OpenFace 2.0's layout: frame, face_id, timestamp, confidence, success, ...,
 *    AU01_r .. AU45_r (intensity 0..5), plus avatarbox's columns avb_AU12_L / avb_AU12_R (one-sided
 *    AU weights 0..1; avb_AU1_L is accepted too) and arkit_<name> (ARKit weights 0..1).
 * Rows are matched by frame number (estimate frame = truth frame + offset); estimate rows of another
 * face_id, or with success 0, count as missing.
 *
 * Each estimate column is compared with the commanded activation of its AU on its side
 * (au_activation), so an estimate of AU45 sees a wink as half a blink, and avb_AU45_L sees both.
 * The mapping table (au_map_build), per scripted target, first column present wins:
 *   FACS target AUn (both sides):      AUnn_r x 0.2 (primary), then avb_AUnn_L and avb_AUnn_R x 1
 *                                      (each compared with the same command, extra rows)
 *   ARKit target, one side (e.g. mouthSmileLeft, AU12, left):  arkit_mouthSmileLeft, else avb_AU12_L
 *   ARKit target, both sides (browInnerUp AU1, jawOpen AU26, ...): arkit_<name>, else AUnn_r x 0.2
 * "Left" is the subject's left (image right), as in the basis and ARKit.
 * Errors name the file, line and column: "est.csv:7: column 'AU12_r': 'x' is not a number". */
#ifndef AVB_AU_CSV_H
#define AVB_AU_CSV_H
#ifdef __cplusplus
extern "C" {
#endif

struct au_table {
    char path[256];
    int n_cols, n_rows;
    char **names;          /* n_cols, trimmed */
    double *v;             /* n_rows * n_cols */
};

/* Returns 0, -errno or -EINVAL (message on stderr). */
int au_table_load(const char *path, struct au_table *t);
void au_table_free(struct au_table *t);
/* Column index of name, or -1. */
int au_table_col(const struct au_table *t, const char *name);
static inline double au_table_at(const struct au_table *t, int row, int col)
{
    return t->v[(long)row * t->n_cols + col];
}

/* For each truth row, the estimate row of the same frame (+offset) for face face_id (-1: none or
 * not successful). row_of[gt->n_rows]. Returns the number of matched rows, or -EINVAL when a table
 * lacks its frame column. */
int au_align(const struct au_table *gt, const struct au_table *est, int face_id, int offset, int *row_of);

#define AU_MAX_PAIRS 256
/* One comparison: ground-truth target column gt_col against estimate column est_col * scale. */
struct au_pair {
    char target[32], column[48];
    int gt_col, est_col;
    double scale;
    int au, side;          /* the target's FACS AU number (0: not known) and side: 0 both, 1 left, 2 right */
    int col_side;          /* side the estimate column measures: 0 both (AUnn_r, bilateral ARKit), 1, 2 */
    int primary;           /* 1: the target's main estimate; 0: an extra one-sided row */
};
/* FACS AU number and side of a basis target name (AU12 -> 12, both; mouthSmileLeft -> 12, left).
 * Returns 0, or -1 for a name the table does not know. */
int au_target_info(const char *name, int *au, int *side);
/* Builds the comparisons for every target column of gt (the columns between timestamp_s and
 * yaw_deg). Targets without any estimate column get a pair with est_col -1. Returns the count. */
int au_map_build(const struct au_table *gt, const struct au_table *est, struct au_pair *pairs, int max);
/* The commanded activation of FACS AU au on side (1 left, 2 right) in truth row: the sum of the
 * weights of every scripted target of that AU that acts on that side (bilateral targets act on
 * both), clamped to [0, 1]; side 0 is the mean of the two sides (a wink is 0.5 of AU45).
 * Worked example: AU45 = 0.2 and eyeBlinkLeft = 1 -> left 1.0, right 0.2, both 0.6. */
double au_activation(const struct au_table *gt, int row, int au, int side);
/* Index range [*first, *end) of gt's target columns. Returns 0 or -EINVAL (message). */
int au_gt_targets(const struct au_table *gt, int *first, int *end);
#ifdef __cplusplus
}
#endif
#endif
