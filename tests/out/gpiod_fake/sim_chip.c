/* SPDX-License-Identifier: Apache-2.0 */
/* sim_chip.c — the simulated chips of sim_chip.h. Test code. */
#include "sim_chip.h"
#include <string.h>

struct sim_chip sim_chip[SIM_CHIPS];
int sim_open_chips, sim_live_requests;

void sim_reset(void)
{
    static const struct sim_chip init[SIM_CHIPS] = {
        { "avb-other", { "x0", "x1", NULL, NULL }, { 0 }, { 0 }, { 0 }, -1 },
        { "avb-sim", { "avb-face", "avb-strobe", "avb-heartbeat", NULL }, { 0 }, { 0 }, { 0 }, -1 },
    };
    memcpy(sim_chip, init, sizeof init);
    sim_open_chips = sim_live_requests = 0;
}

int sim_chip_by_label(const char *label)
{
    for (int c = 0; c < SIM_CHIPS; c++)
        if (sim_chip[c].label && !strcmp(sim_chip[c].label, label)) return c;
    return -1;
}

int sim_line_by_name(int chip, const char *name)
{
    for (int i = 0; i < SIM_LINES; i++)
        if (sim_chip[chip].line[i] && !strcmp(sim_chip[chip].line[i], name)) return i;
    return -1;
}
