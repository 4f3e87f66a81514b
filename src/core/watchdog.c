/* SPDX-License-Identifier: Apache-2.0 */
/* watchdog.c — health gate, service watchdog pings and the optional hardware watchdog (watchdog.h). */
#include "core/watchdog.h"
#include <errno.h>
#include <fcntl.h>
#include <linux/watchdog.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <unistd.h>
#include "core/log.h"

#define M "watchdog"
#define DEV_DEFAULT_TIMEOUT_S 15 /* when the device cannot tell (bcm2835_wdt's maximum is about 15 s) */

#define WS struct avb_wd_settings
const struct avb_cfg_key avb_wd_cfg_keys[] = {
    AVB_CFG_INT(WS, window_ms, 50, 600000, "1000", "the box is healthy while a frame was processed (and, once the outputs are on, an output frame written) within this many ms; only then are READY=1 and the watchdog pings sent"),
    AVB_CFG_STRING(WS, device, "", "hardware watchdog device petted while healthy (e.g. /dev/watchdog0); empty = none (let systemd's RuntimeWatchdogSec= own it)"),
    AVB_CFG_INT(WS, device_timeout_s, 0, 3600, "15", "timeout set on the hardware watchdog (WDIOC_SETTIMEOUT); pets every half of it; 0 = keep the driver's"),
    { 0 },
};
#undef WS

static const char *const source_names[AVB_WD_NSOURCES] = { "frame", "output frame" };

static int open_device(struct avb_wd *wd, const struct avb_wd_settings *s)
{
    int fd = open(s->device, O_WRONLY | O_CLOEXEC);
    if (fd < 0) {
        int e = errno;
        LOG_E(M, "%s: %s: no hardware watchdog", s->device, strerror(e));
        return -e;
    }
    int timeout = s->device_timeout_s;
    if (timeout > 0 && ioctl(fd, WDIOC_SETTIMEOUT, &timeout) != 0) {
        int e = errno;
        if (e == ENOTTY) LOG_W(M, "%s: not a watchdog device (WDIOC_SETTIMEOUT: %s); petting it by writes", s->device, strerror(e));
        else LOG_W(M, "%s: timeout %d s refused (%s)", s->device, s->device_timeout_s, strerror(e));
        timeout = s->device_timeout_s;
    }
    int got = 0;
    if (ioctl(fd, WDIOC_GETTIMEOUT, &got) == 0 && got > 0) timeout = got;
    if (timeout <= 0) timeout = DEV_DEFAULT_TIMEOUT_S;
    wd->dev_fd = fd;
    wd->dev_period_ns = (uint64_t)timeout * 500000000ull; /* half the timeout */
    LOG_I(M, "hardware watchdog %s: timeout %d s, petted every %.1f s while healthy", s->device, timeout, timeout / 2.0);
    return 0;
}

int avb_wd_open(struct avb_wd *wd, const struct avb_wd_settings *s)
{
    memset(wd, 0, sizeof *wd);
    for (int i = 0; i < AVB_WD_NSOURCES; i++) atomic_init(&wd->fed_ns[i], 0);
    atomic_init(&wd->required, 1u << AVB_WD_FRAMES);
    wd->window_ns = (uint64_t)(s->window_ms > 0 ? s->window_ms : 1000) * 1000000ull;
    wd->dev_fd = -1;
    avb_sdn_open(&wd->sdn);
    if (wd->sdn.watchdog_ns)
        LOG_I(M, "service watchdog %.1f s: WATCHDOG=1 every %.1f s while frames arrive", wd->sdn.watchdog_ns / 1e9,
              wd->sdn.watchdog_ns / 2e9);
    avb_sdn_send(&wd->sdn, "STATUS=starting: opening the Kinect");
    return s->device[0] ? open_device(wd, s) : 0;
}

void avb_wd_require(struct avb_wd *wd, enum avb_wd_source src)
{
    atomic_fetch_or_explicit(&wd->required, 1u << src, memory_order_relaxed);
}

/* The first required source that is stale at now_ns, or -1 when all are fresh. */
static int stale_source(struct avb_wd *wd, uint64_t now_ns)
{
    unsigned req = atomic_load_explicit(&wd->required, memory_order_relaxed);
    for (int i = 0; i < AVB_WD_NSOURCES; i++) {
        if (!(req & (1u << i))) continue;
        uint64_t t = atomic_load_explicit(&wd->fed_ns[i], memory_order_relaxed);
        if (!t || now_ns - t > wd->window_ns) return i;
    }
    return -1;
}

int avb_wd_tick(struct avb_wd *wd, uint64_t now_ns)
{
    int stale = stale_source(wd, now_ns);
    if (stale >= 0) {
        if (wd->healthy) {
            wd->healthy = 0;
            avb_sdn_sendf(&wd->sdn, "STATUS=unhealthy: no %s for %llu ms", source_names[stale],
                          (unsigned long long)(wd->window_ns / 1000000ull));
            LOG_W(M, "unhealthy: no %s for %llu ms; watchdog pings stopped", source_names[stale],
                  (unsigned long long)(wd->window_ns / 1000000ull));
        }
        return 0;
    }
    if (!wd->healthy) {
        wd->healthy = 1;
        if (!wd->ready) {
            wd->ready = 1;
            avb_sdn_send(&wd->sdn, "READY=1\nSTATUS=streaming");
        } else {
            avb_sdn_send(&wd->sdn, "STATUS=streaming again");
            LOG_I(M, "healthy again: watchdog pings resumed");
        }
        wd->next_ping_ns = now_ns;
        wd->next_dev_ns = now_ns;
    }
    if (wd->sdn.watchdog_ns && now_ns >= wd->next_ping_ns) {
        if (avb_sdn_send(&wd->sdn, "WATCHDOG=1") == 0) wd->pings++;
        wd->next_ping_ns = now_ns + wd->sdn.watchdog_ns / 2;
    }
    if (wd->dev_fd >= 0 && now_ns >= wd->next_dev_ns) {
        if (write(wd->dev_fd, ".", 1) == 1) wd->pets++; /* any byte but 'V' pets (and re-arms magic close) */
        wd->next_dev_ns = now_ns + wd->dev_period_ns;
    }
    return 1;
}

void avb_wd_grace(struct avb_wd *wd, unsigned grace_s)
{
    if (!wd->sdn.watchdog_ns) return;
    unsigned long long usec = grace_s ? (unsigned long long)grace_s * 1000000ull : wd->sdn.watchdog_ns / 1000ull;
    avb_sdn_sendf(&wd->sdn, "WATCHDOG_USEC=%llu", usec);
}

void avb_wd_status(struct avb_wd *wd, const char *text)
{
    avb_sdn_sendf(&wd->sdn, "STATUS=%s", text);
}

void avb_wd_stop(struct avb_wd *wd, const char *why)
{
    avb_sdn_sendf(&wd->sdn, "STOPPING=1\nSTATUS=%s", why);
    if (wd->dev_fd >= 0) {
        /* magic close: disarms it when the driver allows (no WATCHDOG_NOWAYOUT); otherwise it fires */
        if (write(wd->dev_fd, "V", 1) != 1) LOG_W(M, "hardware watchdog: magic close not written: %s", strerror(errno));
        close(wd->dev_fd);
        wd->dev_fd = -1;
    }
    avb_sdn_close(&wd->sdn);
}
