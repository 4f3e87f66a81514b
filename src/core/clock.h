/* SPDX-License-Identifier: Apache-2.0 */
/* clock.h — monotonic time for latency figures, pacing and timeouts (never wall-clock). */
#ifndef AVB_CLOCK_H
#define AVB_CLOCK_H
#include <stdint.h>
#include <time.h>

static inline uint64_t avb_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000ull + (uint64_t)ts.tv_nsec;
}
/* Sleeps until the absolute monotonic deadline (no drift in periodic loops); EINTR ends it early. */
static inline void avb_sleep_until_ns(uint64_t deadline)
{
    struct timespec ts = { (time_t)(deadline / 1000000000ull), (long)(deadline % 1000000000ull) };
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
}
#endif
