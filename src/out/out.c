/* SPDX-License-Identifier: Apache-2.0 */
/* out.c — the output thread: serial display line, GPIO lines, UDP for avatar apps (out.h). */
#include "out/out.h"
#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include "board.h"
#include "core/clock.h"
#include "core/log.h"
#include "core/watchdog.h"
#include "out/gpio.h"
#include "out/serial.h"
#include "out/udp.h"
#include "out/vmc.h"

#define M "out"
#define NS_PER_MS 1000000ull

enum { L_FACE, L_STROBE, L_HEARTBEAT, L_N };
enum { TX_NONE, TX_FACES, TX_STATUS, TX_RESYNC };

struct out {
    struct avb_wd *wd;        /* NULL: no health gate; else fed after every output that went out */
    struct out_serial_settings serial;
    struct out_gpio_settings gpio;
    struct out_udp_settings udp;
    int max_faces, faces_enabled;
    struct rn *rn;
    pthread_t th;
    int running, stopped;
    _Atomic int stop;
    uint64_t t_start_ns;
    /* serial */
    int ser_on, ser_opened_once;
    struct ser ser;
    struct proto_enc enc;
    uint8_t tx[PROTO_MAX_WIRE];
    size_t tx_len, tx_off;
    int tx_kind, tx_lost, fresh, status_due;
    uint64_t next_reopen_ns;
    /* the newest frame */
    struct out_frame cur;
    struct out_memo memo;
    uint64_t last_seq, last_result_ns;
    /* status */
    _Atomic uint32_t sensor_frames, sensor_dropped;
    _Atomic int sensor_lost;                 /* out_note_lost */
    int lost_seen;                           /* output thread: the state last acted on */
    uint64_t next_status_ns;
    uint32_t mark_results, mark_dropped, mark_link, mark_udp;
    struct proto_status status;
    /* gpio */
    struct gpio_out *gpio_h;
    int gpio_failed, strobe_high, hb_level;
    uint64_t strobe_off_ns, next_hb_ns;
    /* udp */
    int vmc_on, ifm_on;
    struct udp vmc, ifm;
    uint8_t dg[VMC_MAX_DGRAMS][VMC_DGRAM_MAX];
    size_t dglen[VMC_MAX_DGRAMS];
    char ifm_text[IFM_TEXT_MAX];
    struct out_counts c;
};

/* ---- the adapter ---- */

static int16_t cdeg_of_q16(int32_t rad_q16)
{
    /* 18000 / pi = 5729.578 cdeg per radian; q16 -> cdeg with rounding: 11438 (10 deg) -> 1000 */
    int64_t num = (int64_t)rad_q16 * 5729578;
    int64_t v = (num + (num >= 0 ? 32768000 : -32768000)) / 65536000;
    return (int16_t)(v > 32767 ? 32767 : v < -32767 ? -32767 : v);
}
static int16_t mm_of_q4(int32_t q4)
{
    int32_t v = (q4 + (q4 >= 0 ? 8 : -8)) / 16;
    return (int16_t)(v > 32767 ? 32767 : v < -32767 ? -32767 : v);
}

/* The wire carries the AU engine's lists as they are: same channels, same ARKit order. */
_Static_assert((int)PROTO_AU_COUNT == (int)AU_N_CH, "the wire's AU list is the AU engine's channel list");
_Static_assert(PROTO_ARKIT_N == AU_ARKIT_N, "the wire's ARKit list is config/arkit.def");
#define OUT_LOW_CONF_Q15 8192 /* a sample weight (distance x frontality) under 0.25 is low confidence */

void out_faces_from_result(const struct rn_result *res, struct out_memo *memo, struct out_frame *f)
{
    const struct faces_out *fo = &res->faces;
    struct out_memo now = { { 0 }, 0 };
    f->seq = res->seq;
    f->t_ns = res->t_ns;
    f->n = fo->n < PROTO_MAX_FACES ? (fo->n > 0 ? fo->n : 0) : PROTO_MAX_FACES;
    for (int i = 0; i < f->n; i++) {
        const struct faces_face *x = &fo->face[i];
        struct proto_enc_face *o = &f->face[i];
        memset(o, 0, sizeof *o);
        o->id = (uint16_t)x->id;
        uint8_t fl = PROTO_F_NO_AU;
        if (res->au_on && i < res->au.n && res->au.face[i].id == x->id) {
            /* the AU engine's channels and ARKit weights, in the wire's order (the same lists) */
            const struct au_face_out *a = &res->au.face[i];
            memcpy(o->au_q15, a->w_q15, sizeof(int16_t) * AU_N_CH);
            memcpy(o->arkit_q15, a->arkit_q15, sizeof(int16_t) * AU_ARKIT_N);
            fl &= (uint8_t)~PROTO_F_NO_AU;
            if (!a->valid || a->sample_w_q15 < OUT_LOW_CONF_Q15) fl |= PROTO_F_LOW_CONF;
        }
        int seen = 0;
        for (int k = 0; k < memo->n; k++) seen |= memo->id[k] == x->id;
        if (!seen) fl |= PROTO_F_NEW;
        now.id[now.n++] = x->id;
        if (x->state == TRK_COASTING) fl |= PROTO_F_LEAVING;
        if (!x->pose_ok) {
            fl |= PROTO_F_NO_POSE | PROTO_F_LOW_CONF;
        } else {
            const struct pose_result *p = &x->pose;
            o->yaw_cdeg = cdeg_of_q16(p->yaw_q16);
            o->pitch_cdeg = cdeg_of_q16(p->pitch_q16);
            o->roll_cdeg = cdeg_of_q16(p->roll_q16);
            for (int k = 0; k < 3; k++) o->t_mm[k] = mm_of_q4(p->t_mm_q4[k]);
            fl |= p->method == POSE_KABSCH ? PROTO_F_DEPTH : PROTO_F_LOW_CONF;
            int occ = 0;
            for (int k = 0; k < POSE_POINTS; k++) occ += (p->flags[k] & POSE_PT_OCCLUDED) != 0;
            if (occ >= PROTO_OCCLUDED_POINTS) fl |= PROTO_F_OCCLUDED;
        }
        o->flags = fl;
    }
    *memo = now;
}

/* ---- budget ---- */

void out_serial_budget(const struct out_serial_settings *s, int max_faces, uint32_t *need_Bps, uint32_t *line_Bps)
{
    if (max_faces > PROTO_MAX_FACES) max_faces = PROTO_MAX_FACES;
    size_t faces = proto_wire_bytes(proto_faces_payload(max_faces, PROTO_AU_COUNT, s->arkit ? PROTO_ARKIT_N : 0));
    size_t status = proto_wire_bytes(PROTO_HEADER + PROTO_STATUS_BODY);
    *need_Bps = (uint32_t)(faces * (size_t)s->fps + status * 1000 / OUT_STATUS_MS);
    *line_Bps = (uint32_t)(s->baud / 10);   /* 8N1: start + 8 data + stop bits per byte */
}

static int check_budget(const struct out_serial_settings *s, int max_faces)
{
    uint32_t need, line;
    out_serial_budget(s, max_faces, &need, &line);
    if ((uint64_t)need * 100 <= (uint64_t)line * OUT_BUDGET_PCT) {
        LOG_I(M, "serial budget: %u of %u bytes/s (%u%%) for %d face(s)%s at %d frames/s", need, line,
              (unsigned)((uint64_t)need * 100 / line), max_faces, s->arkit ? " with ARKit weights" : "", s->fps);
        return 0;
    }
    int fit = 0;
    static const int rates[] = { 115200, 230400, 460800, 921600, 1000000, 1500000, 2000000, 3000000, 4000000 };
    for (size_t i = 0; i < sizeof rates / sizeof rates[0] && !fit; i++)
        if ((uint64_t)need * 100 <= (uint64_t)(rates[i] / 10) * OUT_BUDGET_PCT) fit = rates[i];
    LOG_E(M, "[serial] baud = %d carries %u bytes/s (8N1), but faces.max_faces = %d with serial.arkit = %s at "
          "serial.fps = %d needs %u bytes/s (limit %d%% = %u): raise serial.baud (%d fits)%s or lower faces.max_faces",
          s->baud, line, max_faces, s->arkit ? "true" : "false", s->fps, need, OUT_BUDGET_PCT,
          (unsigned)((uint64_t)line * OUT_BUDGET_PCT / 100), fit, s->arkit ? ", set serial.arkit = false" : "");
    return -EINVAL;
}

/* ---- open ---- */

static const char *board_or(const char *v, const char *board) { return strcmp(v, "board") ? v : board; }

static int open_gpio(struct out *o)
{
    const char *chip = board_or(o->gpio.chip, BOARD_GPIO_CHIP_LABEL);
    if (!chip[0]) return 0;
    const char *names[L_N] = { board_or(o->gpio.face_line, BOARD_GPIO_LINE_FACE),
                               board_or(o->gpio.strobe_line, BOARD_GPIO_LINE_STROBE),
                               board_or(o->gpio.heartbeat_line, BOARD_GPIO_LINE_HEARTBEAT) };
    int r = gpio_open(gpio_backend_for(chip), chip, names, L_N, "avatarbox", &o->gpio_h);
    if (r) {
        o->gpio_failed = 1;   /* the box runs on; the status frame carries PROTO_FAULT_GPIO */
        LOG_W(M, "GPIO off: chip \"%s\" (lines %s, %s, %s): %s", chip, names[0], names[1], names[2], strerror(-r));
        return 0;
    }
    LOG_I(M, "GPIO chip \"%s\" (%s): face %s, strobe %s, heartbeat %s", chip, gpio_backend_for(chip)->name,
          names[0], names[1], names[2]);
    return 0;
}

size_t out_arena_bytes(void) { return sizeof(struct out) + 64; }

int out_open(const struct out_settings *s, struct avb_arena *a, struct out **out)
{
    *out = NULL;
    struct out *o = AVB_ARENA_NEW(a, struct out, 1, "outputs");
    if (!o) return -ENOMEM;
    o->serial = *s->serial;
    o->gpio = *s->gpio;
    o->udp = *s->udp;
    o->max_faces = s->max_faces;
    o->faces_enabled = s->faces_enabled;
    atomic_init(&o->stop, 0);
    atomic_init(&o->sensor_frames, 0);
    atomic_init(&o->sensor_dropped, 0);
    atomic_init(&o->sensor_lost, 0);
    const char *port = board_or(o->serial.port, BOARD_UART_PATH);
    if (port[0]) {
        int r = check_budget(&o->serial, o->max_faces);
        if (r) return r;
        if (!ser_speed(o->serial.baud)) { LOG_E(M, "[serial] baud = %d is not a termios rate", o->serial.baud); return -EINVAL; }
        ser_init(&o->ser, port, o->serial.baud, o->serial.rtscts);
        proto_enc_init(&o->enc, PROTO_AU_COUNT, o->serial.arkit ? PROTO_ARKIT_N : 0);
        o->ser_on = 1;
        /* An absent port is not an error: the display may be plugged in later. */
        if (ser_present(&o->ser) && ser_open(&o->ser) == 0) { o->ser_opened_once = 1; o->tx[0] = 0; o->tx_len = 1; o->tx_kind = TX_RESYNC; }
        else LOG_W(M, "serial: %s not there yet; it is opened when it appears", port);
    }
    int r = open_gpio(o);
    if (r) return r;
    if (o->udp.vmc[0]) {
        if ((r = udp_open(&o->vmc, o->udp.vmc, OUT_VMC_PORT, "vmc")) != 0) return r;
        o->vmc_on = 1;
    }
    if (o->udp.ifm[0]) {
        if ((r = udp_open(&o->ifm, o->udp.ifm, OUT_IFM_PORT, "ifm")) != 0) return r;
        o->ifm_on = 1;
    }
    *out = o;
    return 0;
}

/* ---- the thread ---- */

static void gpio_put(struct out *o, int line, int v)
{
    if (o->gpio_h && gpio_set(o->gpio_h, line, v)) o->c.gpio_errors++;
}

/* An output went out: the health gate's OUTPUTS source (core/watchdog.h) is fed. */
static void flowed(struct out *o, uint64_t now)
{
    if (o->wd) avb_wd_feed(o->wd, AVB_WD_OUTPUTS, now);
}

static void send_udp(struct out *o)
{
    const struct proto_enc_face *f = o->cur.n > 0 ? &o->cur.face[0] : NULL;
    double t_s = (double)(o->cur.t_ns - o->t_start_ns) / 1e9;
    if (o->vmc_on) {
        int n = vmc_build(f, t_s, o->dg, o->dglen);
        for (int i = 0; i < n; i++) {
            if (udp_send(&o->vmc, o->dg[i], o->dglen[i])) o->c.udp_errors++;
            else { o->c.udp_sent++; flowed(o, avb_now_ns()); }
        }
        if (n < 0) o->c.udp_errors++;
    }
    if (o->ifm_on) {
        int n = ifm_build(f, o->ifm_text, sizeof o->ifm_text);
        if (n < 0 || udp_send(&o->ifm, o->ifm_text, (size_t)n)) o->c.udp_errors++;
        else { o->c.udp_sent++; flowed(o, avb_now_ns()); }
    }
}

static void on_result(struct out *o, const struct rn_result *res, uint64_t now)
{
    if (o->last_seq && res->seq > o->last_seq + 1) o->c.missed += (uint32_t)(res->seq - o->last_seq - 1);
    o->last_seq = res->seq;
    o->last_result_ns = now;
    o->c.results++;
    out_faces_from_result(res, &o->memo, &o->cur);
    if (o->ser_on) {
        if (o->ser.fd < 0) o->c.link_down++;
        else {
            if (o->fresh) o->c.link_dropped++;   /* the waiting frame is replaced: latest state wins */
            o->fresh = 1;
        }
    }
    if (o->gpio_h) {
        gpio_put(o, L_FACE, o->cur.n > 0);
        /* A result within strobe_us of the last (the thread was late) extends the pulse: the
         * controller sees one edge for both, and the merge is counted. */
        if (o->strobe_high) o->c.strobes_merged++;
        else o->c.strobes++;
        uint32_t errs = o->c.gpio_errors;
        gpio_put(o, L_STROBE, 1);
        if (o->c.gpio_errors == errs) flowed(o, now);
        o->strobe_high = 1;
        o->strobe_off_ns = avb_now_ns() + (uint64_t)o->gpio.strobe_us * 1000u;   /* after the edge: >= strobe_us */
    }
    if (o->vmc_on || o->ifm_on) send_udp(o);
}

static uint16_t faults_now(struct out *o, uint32_t dropped)
{
    uint16_t f = 0;
    if (o->status.sensor == PROTO_SENSOR_STALLED || o->status.sensor == PROTO_SENSOR_LOST) f |= PROTO_FAULT_SENSOR;
    if (dropped != o->mark_dropped) f |= PROTO_FAULT_BEHIND;
    if (o->c.link_dropped != o->mark_link) f |= PROTO_FAULT_LINK;
    if (o->gpio_failed || o->c.gpio_errors) f |= PROTO_FAULT_GPIO;
    if (o->c.udp_errors != o->mark_udp) f |= PROTO_FAULT_UDP;
    if (!o->faces_enabled) f |= PROTO_FAULT_FACES;
    return f;
}

static void status_tick(struct out *o, uint64_t now)
{
    if (now < o->next_status_ns) return;
    uint64_t dt = now - (o->next_status_ns - OUT_STATUS_MS * NS_PER_MS);
    struct proto_status *s = &o->status;
    uint32_t dropped = atomic_load_explicit(&o->sensor_dropped, memory_order_relaxed);
    s->fps_c = (uint16_t)((uint64_t)(o->c.results - o->mark_results) * 100000000000ull / (dt ? dt : 1));
    s->frames = o->c.results;
    s->dropped = dropped;
    s->link_dropped = o->c.link_dropped;
    if (!o->last_result_ns) s->sensor = now - o->t_start_ns > 3000 * NS_PER_MS ? PROTO_SENSOR_STALLED : PROTO_SENSOR_STARTING;
    else s->sensor = now - o->last_result_ns > 1000 * NS_PER_MS ? PROTO_SENSOR_STALLED : PROTO_SENSOR_STREAMING;
    if (o->lost_seen) s->sensor = PROTO_SENSOR_LOST;
    s->faults = faults_now(o, dropped);
    s->uptime_s = (uint32_t)((now - o->t_start_ns) / 1000000000ull);
    o->mark_results = o->c.results;
    o->mark_dropped = dropped;
    o->mark_link = o->c.link_dropped;
    o->mark_udp = o->c.udp_errors;
    if (o->ser_on && o->ser.fd >= 0) o->status_due = 1;
    if (o->lost_seen && (o->vmc_on || o->ifm_on)) { /* no results while lost: the avatar relaxes */
        o->cur.n = 0;
        o->cur.t_ns = now;
        send_udp(o);
    }
    o->next_status_ns += OUT_STATUS_MS * NS_PER_MS;
    if (o->next_status_ns <= now) o->next_status_ns = now + OUT_STATUS_MS * NS_PER_MS;
}

static uint32_t t_us_of(uint64_t t_ns) { return (uint32_t)(t_ns / 1000u); }

static void line_lost(struct out *o, int err, uint64_t now)
{
    LOG_W(M, "serial: %s: %s; the port is reopened when it is back", o->ser.path, strerror(-err));
    o->c.write_errors++;
    ser_close(&o->ser);
    o->tx_len = o->tx_off = 0;
    o->fresh = o->status_due = 0;
    o->next_reopen_ns = now + OUT_REOPEN_MS * NS_PER_MS;
}

static void serial_tick(struct out *o, uint64_t now)
{
    if (o->ser.fd < 0) {
        if (now < o->next_reopen_ns) return;
        o->next_reopen_ns = now + OUT_REOPEN_MS * NS_PER_MS;
        if (!ser_present(&o->ser) || ser_open(&o->ser)) return;
        if (o->ser_opened_once) o->c.reopens++;
        o->ser_opened_once = 1;
        o->tx[0] = 0;               /* one 0x00: whatever the receiver holds ends as a (bad) frame */
        o->tx_len = 1;
        o->tx_off = 0;
        o->tx_kind = TX_RESYNC;
    }
    for (int guard = 0; guard < 4; guard++) {
        if (o->tx_off < o->tx_len) {
            ssize_t n = ser_write(&o->ser, o->tx + o->tx_off, o->tx_len - o->tx_off);
            if (n < 0) { line_lost(o, (int)n, now); return; }
            o->tx_off += (size_t)n;
            o->c.bytes += (uint64_t)n;
            if (o->tx_off < o->tx_len) return;     /* the line is full: go on at the next tick */
            if (o->tx_kind == TX_FACES) o->c.faces_sent++;
            else if (o->tx_kind == TX_STATUS) { o->c.status_sent++; o->c.lost_status += o->tx_lost; }
            if (o->tx_kind == TX_FACES || o->tx_kind == TX_STATUS) flowed(o, now);
            o->tx_len = o->tx_off = 0;
        }
        if (o->status_due) {
            o->tx_len = proto_enc_status(&o->enc, t_us_of(now), &o->status, o->tx);
            o->tx_kind = TX_STATUS;
            o->tx_lost = o->status.sensor == PROTO_SENSOR_LOST;
            o->status_due = 0;
        } else if (o->fresh) {
            o->tx_len = proto_enc_faces(&o->enc, t_us_of(o->cur.t_ns), o->cur.face, o->cur.n, o->tx);
            o->tx_kind = TX_FACES;
            o->fresh = 0;
        } else {
            return;
        }
        o->tx_off = 0;
    }
}

static void gpio_tick(struct out *o, uint64_t now)
{
    if (!o->gpio_h) return;
    if (o->strobe_high && now >= o->strobe_off_ns) {
        gpio_put(o, L_STROBE, 0);
        o->strobe_high = 0;
    }
    if (now >= o->next_hb_ns) {
        o->hb_level ^= 1;
        gpio_put(o, L_HEARTBEAT, o->hb_level);
        uint64_t half = (o->status.faults & ~PROTO_FAULT_FACES) ? 100 : 500;   /* 5 Hz on a fault, 1 Hz healthy */
        o->next_hb_ns = now + half * NS_PER_MS;
    }
}

static void *out_main(void *arg)
{
    struct out *o = arg;
    uint64_t next = avb_now_ns();
    while (!atomic_load_explicit(&o->stop, memory_order_acquire)) {
        uint64_t now = avb_now_ns();
        const struct rn_result *res = rn_result_acquire(o->rn);
        if (res) on_result(o, res, now);
        int lost = atomic_load_explicit(&o->sensor_lost, memory_order_relaxed);
        if (lost != o->lost_seen) { /* say it at once, not at the next second */
            o->lost_seen = lost;
            o->next_status_ns = now;
            if (lost && o->gpio_h) gpio_put(o, L_FACE, 0);
            if (!lost) o->last_result_ns = now; /* back: streaming, its first frame is on the way */
        }
        status_tick(o, now);
        if (o->ser_on) serial_tick(o, now);
        gpio_tick(o, now);
        next += OUT_TICK_US * 1000ull;
        if (next < now) next = now + OUT_TICK_US * 1000ull;   /* fell behind: no burst of catch-up ticks */
        avb_sleep_until_ns(next);
    }
    return NULL;
}

void out_set_watchdog(struct out *o, struct avb_wd *wd)
{
    if (o) o->wd = wd;
}

int out_start(struct out *o, struct rn *rn)
{
    if (!o || !(o->ser_on || o->gpio_h || o->vmc_on || o->ifm_on)) return 0;
    if (o->wd) avb_wd_require(o->wd, AVB_WD_OUTPUTS);   /* from now on healthy = frames and outputs */
    o->rn = rn;
    o->t_start_ns = avb_now_ns();
    o->next_status_ns = o->t_start_ns + OUT_STATUS_MS * NS_PER_MS;
    o->next_hb_ns = o->t_start_ns;
    int r = pthread_create(&o->th, NULL, out_main, o);
    if (r) { LOG_E(M, "cannot start the output thread: %s", strerror(r)); return -r; }
    o->running = 1;
    return 0;
}

void out_note_sensor(struct out *o, uint32_t frames, uint32_t dropped)
{
    if (!o) return;
    atomic_store_explicit(&o->sensor_frames, frames, memory_order_relaxed);
    atomic_store_explicit(&o->sensor_dropped, dropped, memory_order_relaxed);
}

void out_note_lost(struct out *o, int lost)
{
    if (o) atomic_store_explicit(&o->sensor_lost, lost ? 1 : 0, memory_order_relaxed);
}

void out_get_counts(const struct out *o, struct out_counts *c)
{
    if (o) *c = o->c;
    else memset(c, 0, sizeof *c);
}

void out_stop(struct out *o)
{
    if (!o || o->stopped) return;
    o->stopped = 1;
    if (o->running) {
        atomic_store_explicit(&o->stop, 1, memory_order_release);
        pthread_join(o->th, NULL);
        o->running = 0;
        /* Best effort: finish the frame on the line, then a last status saying the input ended. */
        uint64_t now = avb_now_ns();
        if (o->ser_on && o->ser.fd >= 0) {
            for (int i = 0; i < 50 && o->tx_off < o->tx_len; i++) {
                ser_wait_writable(&o->ser, 10);
                serial_tick(o, now);
            }
            if (o->tx_off >= o->tx_len) {
                o->status.sensor = PROTO_SENSOR_GONE;
                o->status.frames = o->c.results;
                o->status.link_dropped = o->c.link_dropped;
                o->status_due = 1;
                o->fresh = 0;
                serial_tick(o, now);
                for (int i = 0; i < 50 && o->tx_off < o->tx_len; i++) {
                    ser_wait_writable(&o->ser, 10);
                    serial_tick(o, now);
                }
            }
        }
    }
    const struct out_counts *c = &o->c;
    if (o->ser_on)
        LOG_I(M, "serial %s: %u faces frames and %u status frames sent (%llu bytes), %u dropped while the line was busy, "
              "%u while it was closed, %u reopens", o->ser.path, c->faces_sent, c->status_sent, (unsigned long long)c->bytes,
              c->link_dropped, c->link_down, c->reopens);
    if (o->gpio_h) LOG_I(M, "gpio: %u frame strobes (%u results merged into a pulse still high), %u errors", c->strobes,
                         c->strobes_merged, c->gpio_errors);
    if (o->vmc_on || o->ifm_on) LOG_I(M, "udp: %u datagrams sent, %u errors", c->udp_sent, c->udp_errors);
    if (c->results) LOG_I(M, "output thread: %u results taken, %u overtaken", c->results, c->missed);
    if (o->ser_on) ser_close(&o->ser);
    if (o->gpio_h) gpio_close(o->gpio_h);
    o->gpio_h = NULL;
    if (o->vmc_on) udp_close(&o->vmc);
    if (o->ifm_on) udp_close(&o->ifm);
    o->ser_on = o->vmc_on = o->ifm_on = 0;
}
