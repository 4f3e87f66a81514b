/* SPDX-License-Identifier: Apache-2.0 */
/* bench_au.c — au_frame for 4 faces with expressions and head motion (synthetic, au_synth.h):
 * mean, p99 and worst frame time (thread CPU time) over 3000 frames, the refresh budget at its
 * default and at 4x. */
#include <stdio.h>
#include <string.h>
#include <math.h>
#include "au/au.h"
#include "au_synth.h"
#include <time.h>
#include "core/clock.h"

/* Thread CPU time: a shared build host preempts the process; wall time would time the others. */
static uint64_t cpu_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (uint64_t)ts.tv_sec * 1000000000ull + (uint64_t)ts.tv_nsec;
}

#define NF 3000
static uint8_t mem[4 << 20];
static struct pose_result pose[NF][4];
static struct lm_px_q8 allpts[NF][4][POSE_POINTS];

static void run(int budget, int depth)
{
    struct au_settings s;
    au_settings_default(&s);
    s.refresh_budget = budget;
    struct avb_arena a;
    memset(mem, 0, sizeof mem); /* prefault, as the appliance's MAP_POPULATE arena */
    avb_arena_init(&a, "bench", mem, sizeof mem);
    struct au *au;
    if (au_open(&s, NULL, &a, &au)) { printf("au_open failed\n"); return; }
    struct as_person p[4];
    for (int k = 0; k < 4; k++) as_person_make(&p[k], 40u + (uint32_t)k, 1.0);
    uint32_t seed = 7;
    for (int f = 0; f < NF; f++)
        for (int k = 0; k < 4; k++) {
            double act[AU_N_CH];
            for (int c = 0; c < AU_N_CH; c++) act[c] = 0.5 + 0.5 * sin(f * 0.05 * (1 + c % 5) + k + c);
            struct as_view v = { 0.3 * sin(f * 0.02 + k), 0.15 * sin(f * 0.03), 0, { (k - 1.5) * 200, 0, 900 }, 0.3, depth, 1.5 };
            as_frame(&p[k], act, &v, &seed, allpts[f][k], &pose[f][k]);
        }
    double sum = 0, worst = 0;
    static double us_all[NF];
    static struct au_out out;
    for (int f = 0; f < NF; f++) {
        struct au_face_in in[4];
        for (int k = 0; k < 4; k++) in[k] = (struct au_face_in){ 1u + (uint32_t)k, 1, allpts[f][k], &pose[f][k], 1, NULL };
        uint64_t t0 = cpu_ns();
        au_frame(au, in, 4, (uint64_t)(f + 1) * 33333333ull, &out);
        double us = (cpu_ns() - t0) / 1e3;
        sum += us;
        us_all[f] = us;
        if (us > worst) worst = us;
    }
    /* p99: the worst frame on a shared host is usually a preemption, not the algorithm */
    for (int i = 1; i < NF; i++)
        for (int j = i; j > 0 && us_all[j - 1] > us_all[j]; j--) { double t = us_all[j]; us_all[j] = us_all[j - 1]; us_all[j - 1] = t; }
    printf("au_frame (thread CPU time), 4 faces, %s, refresh_budget %d: mean %.1f us, p99 %.1f us, worst %.1f us per frame (%d frames)\n",
           depth ? "depth points" : "PnP", budget, sum / NF, us_all[NF * 99 / 100], worst, NF);
}

int main(void)
{
    run(16, 0);
    run(16, 1);
    run(64, 0);
    return 0;
}
