/* SPDX-License-Identifier: Apache-2.0 */
/* bench_core — fixed-point helpers against libm doubles (the peer), and SPSC ring throughput.
 * Prints ns per call; nothing is asserted (figures depend on the machine and its load). */
#include "core/clock.h"
#include "core/fixed.h"
#include "core/ring.h"
#include <math.h>
#include <pthread.h>
#include <stdio.h>

#define N 2000000
static volatile int64_t sink_i;
static volatile double sink_d;
static int32_t in_a[1024], in_b[1024];
static double d_a[1024], d_b[1024];

static double per_call(uint64_t t0) { return (double)(avb_now_ns() - t0) / N; }

static void bench_math(void)
{
    uint32_t x = 12345;
    for (int i = 0; i < 1024; i++) {
        x = x * 1664525u + 1013904223u; /* LCG (Numerical Recipes constants) */
        in_a[i] = (int32_t)(x >> 8) - (1 << 23); /* +-128 in q16 */
        x = x * 1664525u + 1013904223u;
        in_b[i] = (int32_t)(x >> 8) - (1 << 23);
        d_a[i] = q16_to_double(in_a[i]);
        d_b[i] = q16_to_double(in_b[i]);
    }
    uint64_t t;
    int64_t acc = 0;
    double dacc = 0;
#define BENCH(label, expr_i, expr_d) \
    t = avb_now_ns(); for (int i = 0; i < N; i++) acc += (expr_i); double fi = per_call(t); sink_i = acc; \
    t = avb_now_ns(); for (int i = 0; i < N; i++) dacc += (expr_d); double fd = per_call(t); sink_d = dacc; \
    printf("%-10s fixed %6.2f ns   libm/double %6.2f ns\n", label, fi, fd);
    { BENCH("sin", q16_sin(in_a[i & 1023]), sin(d_a[i & 1023])) }
    { BENCH("atan2", q16_atan2(in_a[i & 1023], in_b[i & 1023]), atan2(d_a[i & 1023], d_b[i & 1023])) }
    { BENCH("sqrt", q16_sqrt(in_a[i & 1023] & 0x7fffffff), sqrt(fabs(d_a[i & 1023]))) }
    { BENCH("mul", q16_mul(in_a[i & 1023], in_b[i & 1023]), d_a[i & 1023] * d_b[i & 1023]) }
    { BENCH("div", q16_div(in_a[i & 1023], in_b[i & 1023] | 1), d_a[i & 1023] / d_b[i & 1023]) }
#undef BENCH
}

static struct avb_ring ring;
static uint64_t slots[256];

static void *consumer(void *arg)
{
    (void)arg;
    uint64_t v, sum = 0;
    for (long n = 0; n < N;)
        if (avb_ring_pop(&ring, &v) == 0) { sum += v; n++; }
    sink_i = (int64_t)sum;
    return NULL;
}

static void bench_ring(void)
{
    avb_ring_init(&ring, slots, sizeof slots[0], 256);
    uint64_t v = 0, t = avb_now_ns();
    for (long i = 0; i < N; i++) { avb_ring_push(&ring, &i); avb_ring_pop(&ring, &v); }
    printf("ring       push+pop same thread %6.2f ns\n", per_call(t));
    pthread_t c;
    t = avb_now_ns();
    pthread_create(&c, NULL, consumer, NULL);
    for (uint64_t i = 0; i < N;)
        if (avb_ring_push(&ring, &i) == 0) i++;
    pthread_join(c, NULL);
    printf("ring       producer->consumer threads %6.2f ns per element (2 threads on a shared machine)\n", per_call(t));
}

int main(void)
{
    bench_math();
    bench_ring();
    return 0;
}
