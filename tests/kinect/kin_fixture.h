/* SPDX-License-Identifier: Apache-2.0 */
/* kin_fixture.h — test helper: fake Kinect layouts and an arena for kin_open. */
#ifndef KIN_FIXTURE_H
#define KIN_FIXTURE_H
#include <stdlib.h>
#include "core/arena.h"
#include "fake_usb.h"
#include "kinect/kinect.h"

static struct avb_arena fx_arena;
static uint8_t *fx_mem;
#define FX_MEM (24u << 20)

static inline void fx_arena_reset(void)
{
    if (!fx_mem) fx_mem = malloc(FX_MEM);
    avb_arena_init(&fx_arena, "test", fx_mem, FX_MEM);
}

/* ids: 0 camera, 1 motor, 2 audio (same bus and parent) */
static inline void fx_1414(void)
{
    fake_reset();
    fake_add(0x02ae, 0x010B, 1, 5, 0x0104, 1, "A00362A08602047A");
    fake_add(0x02b0, 0x010B, 1, 4, 0x0104, 1, NULL);
    fake_add(0x02ad, 0x010B, 1, 6, 0x0104, 1, "A44887C10800045A");
    fx_arena_reset();
}
static inline void fx_1473(int audio_ifaces)
{
    fake_reset();
    fake_cam.fixed_len = 334;
    fake_add(0x02ae, 0x0200, 2, 7, 0x0203, 1, "0000000000000000");
    fake_add(0x02ad, 0x0200, 2, 8, 0x0203, (uint8_t)audio_ifaces, "B44446A11482041B");
    fx_arena_reset();
}
static inline struct kin_settings fx_settings(void)
{
    struct kin_settings s;
    kin_settings_default(&s);
    s.cmd_retry_us = 0; /* tests need no real waiting */
    return s;
}
#endif
