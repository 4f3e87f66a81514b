/* SPDX-License-Identifier: Apache-2.0 */
/* bench_landmarks — landmark fitting time per face: our fixed path, our float path and dlib
 * (lm_oracle, same grey bytes and boxes, same run, single thread), plus the blob load time.
 * Faces: the 48-face test set of lm_testdata.h (needs ../shared/data). Prints figures only. */
#include "lm_testdata.h"
#include "landmarks/lm_internal.h"
#include "core/clock.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define REPS 20

static const char *shared_data(void)
{
    const char *p = getenv("AVATARBOX_SHARED_DATA");
    FILE *f;
    if (p && *p)
        return p;
    if (!(f = fopen("../shared/data/README.md", "r")))
        return NULL;
    fclose(f);
    return "../shared/data";
}

static struct lm_model *load_timed(const char *path, void **mem, size_t *need, double ms[3])
{
    struct lm_model *m = NULL;
    size_t mapped;
    if (lm_model_arena_bytes(path, need) != 0 || !(*mem = avb_arena_map(*need, &mapped)))
        return NULL;                                  /* the appliance's mapping: huge pages, prefaulted */
    *need = mapped;
    for (int i = 0; i < 3; i++) {
        struct avb_arena a;
        avb_arena_init(&a, "bench", *mem, *need);
        uint64_t t0 = avb_now_ns();
        if (lm_model_load(path, &a, &m) != 0)
            return NULL;
        ms[i] = (double)(avb_now_ns() - t0) / 1e6;
    }
    return m;
}

static void fit(const struct lm_model *m, const struct lmt_set *s, int i, int use_float, long *sink)
{
    const struct lmt_image *im = &s->img[s->c[i].img];
    struct lm_shape out;
    if (use_float)
        lm_fit_float(m, &(struct avb_grey){ im->pix, im->w, im->h, im->w }, &s->c[i].box, &out);
    else
        lm_fit_fixed(m, &(struct avb_grey){ im->pix, im->w, im->h, im->w }, &s->c[i].box, &out);
    *sink += out.px[30].x;
}

/* The statistics of lm_oracle, both robust against other processes on a shared machine:
 * pass = best of REPS passes over all faces, per face (leaves stream from DRAM: 48 faces touch
 * ~96 MB of dlib's leaves, ~48 MB of ours); warm = per face the best of REPS runs, averaged. */
static void time_path(const struct lm_model *m, const struct lmt_set *s, int use_float, double *pass, double *warm)
{
    long sink = 0;
    *pass = 1e30;
    *warm = 0;
    for (int r = 0; r < REPS; r++) {
        uint64_t t0 = avb_now_ns();
        for (int i = 0; i < s->n; i++)
            fit(m, s, i, use_float, &sink);
        double us = (double)(avb_now_ns() - t0) / 1e3 / s->n;
        *pass = us < *pass ? us : *pass;
    }
    for (int i = 0; i < s->n; i++) {
        double best = 1e30;
        for (int r = 0; r < REPS; r++) {
            uint64_t t0 = avb_now_ns();
            fit(m, s, i, use_float, &sink);
            double us = (double)(avb_now_ns() - t0) / 1e3;
            best = us < best ? us : best;
        }
        *warm += best / s->n;
    }
    if (sink == 42)
        printf(" ");
}

/* cold = each fit after 48 MB were written (L1, L2 and the shared L3 evicted, as the other stages
 * and other processes do between two frames of the loop): median over every face, 3 times.
 * idle_ms > 0: then the thread also sleeps that long before the fit, as the processing thread waits
 * for the next frame. Measured on the 2-core VM host: the sleep alone costs more than the eviction
 * (the idle vCPU's caches, TLBs and page-walk caches are someone else's when it wakes; spinning
 * 3 ms after waking does not bring the time back, so it is not a clock ramp). */
static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}
static double time_cold(const struct lm_model *m, const struct lmt_set *s, int idle_ms)
{
    enum { EVICT = 48 << 20, ROUNDS = 3 };
    static double t[ROUNDS * LMT_MAX_CASES];
    volatile uint8_t *ev = malloc(EVICT);
    long sink = 0;
    int n = 0;
    if (!ev) return 0;
    for (int r = 0; r < ROUNDS; r++)
        for (int i = 0; i < s->n; i++) {
            for (size_t k = 0; k < EVICT; k += 64) ev[k]++;
            if (idle_ms > 0)
                nanosleep(&(struct timespec){ 0, idle_ms * 1000000L }, NULL);
            uint64_t t0 = avb_now_ns();
            fit(m, s, i, 0, &sink);
            t[n++] = (double)(avb_now_ns() - t0) / 1e3;
        }
    free((void *)ev);
    qsort(t, (size_t)n, sizeof t[0], cmp_dbl);
    if (sink == 42) printf(" ");
    return t[n / 2];
}

int main(void)
{
    static struct lmt_set set;
    void *fmem = NULL, *rmem = NULL;
    size_t fneed = 0, rneed = 0;
    double fms[3], rms[3];
    struct lm_model *fm = load_timed(lmt_blob_path(), &fmem, &fneed, fms);
    struct lm_model *rm = load_timed(lmt_ref_path(), &rmem, &rneed, rms);
    if (!fm || !rm) {
        printf("bench_landmarks: build/models/lm68.bin / lm68_ref.bin missing: run make\n");
        return 1;
    }
    printf("blob load (lm68.bin, %.1f MB, CRC checked): first %.1f ms, then %.1f / %.1f ms\n",
           (double)fneed / 1e6, fms[0], fms[1], fms[2]);
    printf("blob load (lm68_ref.bin, %.1f MB, tests only): first %.1f ms, then %.1f / %.1f ms\n",
           (double)rneed / 1e6, rms[0], rms[1], rms[2]);
    int rc = lmt_load(&set, shared_data(), fm, REPS);
    if (rc) {
        printf("bench_landmarks: face timing skipped: %s\n", set.why);
        return 0;
    }
    double fx_pass, fx_warm, fl_pass, fl_warm;
    time_path(fm, &set, 0, &fx_pass, &fx_warm);
    time_path(rm, &set, 1, &fl_pass, &fl_warm);
    printf("landmarks per face, %d faces, single thread, best of %d (us; pass = all faces in turn,\n"
           "warm = the same face repeated):\n", set.n, REPS);
    printf("                 pass      warm\n");
    printf("  ours fixed  %8.1f  %8.1f\n", fx_pass, fx_warm);
    printf("  ours float  %8.1f  %8.1f\n", fl_pass, fl_warm);
    printf("  dlib 19.24  %8.1f  %8.1f   (dlib deserialize: %.0f ms)\n", set.dlib_us_pass, set.dlib_us_warm,
           set.dlib_load_ms);
    printf("  ours fixed, cold caches before each fit (what the loop meets): median %.1f us\n", time_cold(fm, &set, 0));
    printf("  ours fixed, evicted and 30 ms asleep before each fit (the loop's one face per frame): median %.1f us\n",
           time_cold(fm, &set, 30));
    printf("  speed-up vs dlib: fixed %.2fx pass, %.2fx warm; float %.2fx pass, %.2fx warm\n",
           set.dlib_us_pass / fx_pass, set.dlib_us_warm / fx_warm, set.dlib_us_pass / fl_pass,
           set.dlib_us_warm / fl_warm);
    lmt_free(&set);
    avb_arena_unmap(fmem, fneed);
    avb_arena_unmap(rmem, rneed);
    return 0;
}
