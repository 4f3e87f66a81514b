/* SPDX-License-Identifier: Apache-2.0 */
/* progress.h — the progress of a long build step (the model converters) for whoever watches it.
 *
 *   struct avb_progress p;
 *   avb_progress_init(&p, stderr);
 *   for (...) avb_progress_set(&p, "parse", done, total);   // a terminal: "  parse  [####....]  42%"
 *   avb_progress_end(&p);                                   // the bar erased
 *   fprintf(stderr, "lm_convert: IN -> OUT: ... in 0.8 s\n"); // the step's one summary line
 *
 * On a terminal (isatty of the stream) one line is redrawn in place with '\r' at most once per
 * percent and erased by avb_progress_end, so what stays on the screen is the step's summary line.
 * Not a terminal (make's output in a log, a pipe) nothing is written while the step runs: a log
 * gets only the summary line, never a run of bars or of '\r'-joined updates.
 * AVATARBOX_PROGRESS=tty or =log forces either mode (tests). stream NULL: nothing at all.
 * Build-time tools only (stdio, no arena): never in the appliance loop. */
#ifndef AVB_PROGRESS_H
#define AVB_PROGRESS_H
#include <stdint.h>

struct avb_progress {
    void *stream;   /* FILE *, or NULL */
    int tty;        /* 1: draw the bar */
    int last_pct;   /* the percentage drawn last, -1 none */
    int drawn;      /* a bar is on the line */
    const char *what; /* the step drawn last */
};

void avb_progress_init(struct avb_progress *p, void *stream);
/* The step `what` has done `done` of `total` (any unit). */
void avb_progress_set(struct avb_progress *p, const char *what, uint64_t done, uint64_t total);
/* Erases the bar (terminal); nothing otherwise. */
void avb_progress_end(struct avb_progress *p);
#endif
