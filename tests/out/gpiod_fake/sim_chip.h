/* SPDX-License-Identifier: Apache-2.0 */
/* sim_chip.h — the simulated GPIO chips behind the test stand-ins of libgpiod 1.6
 * (gpiod1_fake.c) and 2.x (gpiod2_fake.c): what test_gpio_seq.c sets up and reads back. Chip i is
 * SIM_DEV_DIR/gpiochip<i> for the 2.x stand-in; every handle the stand-ins hand out is counted
 * until it is closed or released, so a test sees what a failed open leaves behind. Test code. */
#ifndef TESTS_GPIO_SIM_CHIP_H
#define TESTS_GPIO_SIM_CHIP_H

#define SIM_CHIPS 2
#define SIM_LINES 4

struct sim_chip {
    const char *label;
    const char *line[SIM_LINES]; /* names; NULL: no such line */
    int requested[SIM_LINES];
    int level[SIM_LINES];
    int sets[SIM_LINES];         /* value writes */
    int refuse;                  /* line whose request fails with EBUSY, -1 none */
};
extern struct sim_chip sim_chip[SIM_CHIPS];
extern int sim_open_chips, sim_live_requests;

void sim_reset(void);
/* The stand-in's chip and line for a name, -1 when absent. */
int sim_chip_by_label(const char *label);
int sim_line_by_name(int chip, const char *name);
#endif
