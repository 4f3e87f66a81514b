/* SPDX-License-Identifier: Apache-2.0 */
/* watchdog.h — the health gate: readiness and watchdog pings only while the box really works.
 *
 * Health sources are fed by the threads that see work done: AVB_WD_FRAMES by the processing thread
 * for every frame it processed, AVB_WD_OUTPUTS by the output thread after each output frame written.
 * A source counts as healthy when it was fed within `window_ms`; FRAMES is always required, OUTPUTS
 * once the output module calls avb_wd_require(wd, AVB_WD_OUTPUTS) at open (until then frames alone
 * decide). avb_wd_tick(), called by the processing thread on every pass of its loop, then:
 *   - sends READY=1 (with a STATUS= line) the first time every required source is healthy: systemd
 *     (Type=notify) only then considers the service started, and a unit ordered after it (marking an
 *     update good) runs only after the first valid frame (and output byte);
 *   - while healthy, sends WATCHDOG=1 every half of $WATCHDOG_USEC and pets the hardware watchdog
 *     (when [watchdog] device is set) every half of its timeout;
 *   - on the transition to unhealthy sends one STATUS= naming the stale source and stops pinging,
 *     so systemd's WatchdogSec= (or the hardware watchdog) acts if it stays that way.
 * avb_wd_stop() sends STOPPING=1 and disarms the hardware watchdog (magic close 'V').
 *
 * Threads: avb_wd_feed and avb_wd_require are lock-free (one relaxed atomic store each) and may be
 * called from any thread; open/tick/status/stop from the processing thread only.
 * Memory: none after open (the object is the caller's; messages are formatted on the stack).
 * Errors: open returns -errno for a hardware watchdog that cannot be opened (logged with the path);
 * notification failures are counted (struct avb_sdn).
 * Worked example: WATCHDOG_USEC=2000000, window_ms 1000: frames every 33 ms -> READY=1 at the first
 * frame, WATCHDOG=1 at t = 0, 1.0, 2.0 s...; frames stop at t = 5.3 s -> still healthy until 6.3 s
 * (one more ping at 6.0 s), then "STATUS=unhealthy: no frame for 1000 ms" and no ping: systemd
 * kills the service at about 8.0 s (WatchdogSignal=SIGABRT) and Restart= applies. */
#ifndef AVB_WATCHDOG_H
#define AVB_WATCHDOG_H
#include <stdatomic.h>
#include <stdint.h>
#include "core/config.h"
#include "core/sdnotify.h"

/* [watchdog] settings (config/avatarbox.conf). */
#define AVB_WD_PATH_MAX 64
struct avb_wd_settings {
    int window_ms;                   /* a source fed longer ago than this is unhealthy */
    char device[AVB_WD_PATH_MAX];    /* hardware watchdog, e.g. /dev/watchdog0; "" = none */
    int device_timeout_s;            /* WDIOC_SETTIMEOUT; 0 = keep the driver's */
};
extern const struct avb_cfg_key avb_wd_cfg_keys[];

enum avb_wd_source { AVB_WD_FRAMES, AVB_WD_OUTPUTS, AVB_WD_NSOURCES };

struct avb_wd {
    _Atomic uint64_t fed_ns[AVB_WD_NSOURCES]; /* last feed (monotonic ns), 0 = never */
    _Atomic unsigned required;                /* bit per source */
    uint64_t window_ns;
    struct avb_sdn sdn;
    int dev_fd;                               /* hardware watchdog, -1 = none */
    uint64_t dev_period_ns, next_dev_ns;
    uint64_t next_ping_ns;
    int ready, healthy;
    uint32_t pings, pets;                     /* WATCHDOG=1 sent, hardware pets written */
};

/* Reads the notification environment (avb_sdn_open) and opens the hardware watchdog when set.
 * 0 or -errno (the hardware watchdog could not be opened or configured: logged; the object stays
 * usable without it). Sends STATUS=starting. */
int avb_wd_open(struct avb_wd *wd, const struct avb_wd_settings *s);
void avb_wd_require(struct avb_wd *wd, enum avb_wd_source src);
static inline void avb_wd_feed(struct avb_wd *wd, enum avb_wd_source src, uint64_t now_ns)
{
    atomic_store_explicit(&wd->fed_ns[src], now_ns, memory_order_relaxed);
}
/* Returns 1 while healthy, 0 otherwise (see the top comment). */
int avb_wd_tick(struct avb_wd *wd, uint64_t now_ns);
/* While the sensor is away and the box reconnects (the Kinect left): grace_s > 0 sends
 * WATCHDOG_USEC=grace_s x 10^6 (systemd >= 236 restarts its timer with that timeout), so the
 * service is not killed while it waits, with no ping (the frames stopped); grace_s = 0 restores the
 * environment's WATCHDOG_USEC (on the reconnect; the pings resume with the frames). A no-op
 * without a service watchdog. */
void avb_wd_grace(struct avb_wd *wd, unsigned grace_s);
/* STATUS=<text> (one line, for `systemctl status`); a no-op without a manager. */
void avb_wd_status(struct avb_wd *wd, const char *text);
/* STOPPING=1 with a final STATUS=<why>, hardware watchdog disarmed and closed. */
void avb_wd_stop(struct avb_wd *wd, const char *why);
#endif
