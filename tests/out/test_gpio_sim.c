/* SPDX-License-Identifier: Apache-2.0 */
/* test_gpio_sim.c — the real libgpiod backend of the GPIO HAL against the kernel's gpio-sim: a
 * simulated chip with lines named avb-face, avb-strobe, avb-heartbeat is made through configfs,
 * found by its label, requested, driven, and every level read back from the simulator's sysfs.
 * Needs root, configfs and the gpio-sim module; without them it skips and says which is missing.
 * Without them too: a chip label the system lacks fails the open with a message naming the label. */
#include "../support/test.h"
#include <dirent.h>
#include <errno.h>
#include <sys/stat.h>
#include <unistd.h>
#include "out/gpio.h"
#include "../support/log_capture.h"

#define SIM "/sys/kernel/config/gpio-sim"
#define DEV SIM "/avbtest"

static int put(const char *path, const char *v)
{
    FILE *f = fopen(path, "w");
    if (!f) return -errno;
    int r = fputs(v, f) < 0 ? -EIO : 0;
    return fclose(f) ? -errno : r;
}

static int get(const char *path, char *buf, size_t n)
{
    FILE *f = fopen(path, "r");
    if (!f) return -errno;
    char *r = fgets(buf, (int)n, f);
    fclose(f);
    if (!r) return -EIO;
    buf[strcspn(buf, "\n")] = 0;
    return 0;
}

static void teardown(void)
{
    put(DEV "/live", "0");
    const char *lines[] = { DEV "/bank0/line0", DEV "/bank0/line1", DEV "/bank0/line2" };
    for (int i = 0; i < 3; i++) rmdir(lines[i]);
    rmdir(DEV "/bank0");
    rmdir(DEV);
}

TEST(libgpiod_backend_on_gpio_sim)
{
    if (access("/sys/kernel/config", F_OK)) SKIP("no configfs at /sys/kernel/config (kernel without CONFIG_CONFIGFS_FS, or not mounted)");
    if (access(SIM, F_OK) && system("modprobe gpio-sim >/dev/null 2>&1") != 0)
        SKIP("the gpio-sim kernel module cannot be loaded (modprobe gpio-sim failed; this kernel has no module support)");
    if (access(SIM, F_OK)) SKIP("gpio-sim loaded but " SIM " is absent");
    if (geteuid() != 0) SKIP("making a gpio-sim chip needs root");
    teardown();
    char path[256], name[64], label[64], chipname[64], v[32];
    CHECK_EQ_INT(mkdir(DEV, 0755), 0);
    CHECK_EQ_INT(mkdir(DEV "/bank0", 0755), 0);
    CHECK_EQ_INT(put(DEV "/bank0/num_lines", "3"), 0);
    snprintf(label, sizeof label, "avb-sim-%d", (int)getpid());
    CHECK_EQ_INT(put(DEV "/bank0/label", label), 0);
    const char *names[] = { "avb-face", "avb-strobe", "avb-heartbeat" };
    for (int i = 0; i < 3; i++) {
        snprintf(path, sizeof path, DEV "/bank0/line%d", i);
        CHECK_EQ_INT(mkdir(path, 0755), 0);
        snprintf(path, sizeof path, DEV "/bank0/line%d/name", i);
        CHECK_EQ_INT(put(path, names[i]), 0);
    }
    CHECK_EQ_INT(put(DEV "/live", "1"), 0);
    CHECK_EQ_INT(get(DEV "/dev_name", name, sizeof name), 0);
    CHECK_EQ_INT(get(DEV "/bank0/chip_name", chipname, sizeof chipname), 0);
    struct gpio_out *g = NULL;
    int r = gpio_open(&gpio_ops_gpiod, label, names, 3, "avatarbox-test", &g);
    CHECK_EQ_INT(r, 0);
    if (r) { teardown(); return; }
    int bad = 0;
    for (int step = 0; step < 8; step++) {
        int line = step % 3, val = (step / 3 + 1) & 1;
        CHECK_EQ_INT(gpio_set(g, line, val), 0);
        snprintf(path, sizeof path, "/sys/devices/platform/%s/%s/sim_gpio%d/value", name, chipname, line);
        if (get(path, v, sizeof v) || atoi(v) != val) bad++;
    }
    CHECK_EQ_INT(bad, 0);
    gpio_close(g);
    for (int i = 0; i < 3; i++) {                /* closing leaves every line low */
        snprintf(path, sizeof path, "/sys/devices/platform/%s/%s/sim_gpio%d/value", name, chipname, i);
        CHECK(get(path, v, sizeof v) == 0 && atoi(v) == 0);
    }
    const char *wrong[] = { "avb-face", "avb-no-such-line" };
    capture_start();
    r = gpio_open(&gpio_ops_gpiod, label, wrong, 2, "avatarbox-test", &g);
    capture_stop();
    CHECK(r < 0 && g == NULL);
    CHECK(strstr(logbuf, label) != NULL && strstr(logbuf, "\"avb-no-such-line\"") != NULL);
    teardown();
}

TEST(a_missing_chip_is_named)
{
    const char *names[] = { "avb-face", "avb-strobe" };
    struct gpio_out *g = (struct gpio_out *)&g;  /* set to NULL by a failed open */
    capture_start();
    int r = gpio_open(&gpio_ops_gpiod, "avb-no-such-chip", names, 2, "avatarbox-test", &g);
    capture_stop();
    CHECK(r < 0);
    CHECK(g == NULL);
    CHECK(strstr(logbuf, "\"avb-no-such-chip\"") != NULL);
    CHECK_EQ_INT(gpio_set(g, 0, 1), -EBADF);
}

int main(void)
{
    RUN(libgpiod_backend_on_gpio_sim);
    RUN(a_missing_chip_is_named);
    return test_summary();
}
