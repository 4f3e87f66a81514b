/* SPDX-License-Identifier: Apache-2.0 */
/* cmd_display.c — `avatarbox display`: the reference display controller on a host. Reads the box's
 * serial stream, decodes it with the portable decoder (out/proto_dec.h), drives the blendshape
 * avatar with the received weights and head pose, renders it with the preview renderer, and
 * reports CRC errors, COBS errors and sequence gaps. */
#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "app/commands.h"
#include "core/paths.h"
#include "blend/blend_basis.h"
#include "blend/blend_eval.h"
#include "core/arena.h"
#include "core/clock.h"
#include "core/log.h"
#include "core/sig.h"
#include "out/proto_dec.h"
#include "out/serial.h"
#include "core/cli.h"
#include "host/cmd/cmd_panel.h"
#include "preview/pv_fb.h"
#include "preview/pv_io.h"
#include "preview/pv_video.h"
#include "preview/pv_raster.h"

#define M "display"

static int usage(FILE *f)
{
    fprintf(f, "usage: avatarbox display --port DEVICE [options]\n"
               "  --port DEV          the line from the box (e.g. /dev/ttyUSB0, a pty)\n"
               "  --baud N            line rate (default 921600; must match [serial] baud)\n"
               "  --basis FILE        basis blob (default basis/face.avbs of the data folder, docs/install.md)\n"
               "  --panels N          avatar panels side by side, one per face (default 1, at most 4)\n"
               "  --size WxH          size of one panel (default 320x360)\n"
               "  --png FILE.png      the last rendered frame, written at the end\n"
               "  --out FILE.avi      every rendered frame as MJPG video\n"
               "  --fb DEV            show every rendered frame on a framebuffer (--fb-geometry WxHxBPP: a file)\n"
               "  --no-render         decode and count only\n"
               "  --dump              one line per message on stdout\n"
               "  --hex               the payload of every accepted frame as hex on stdout (tests)\n"
               "  --frames N          stop after N faces frames\n"
               "  --idle-ms MS        stop when no byte came for MS ms (after the first one)\n"
               "  --until-end         stop at the box's last status frame (sensor state: gone)\n"
               "Ends with one line: display: frames=... crc=... cobs=... gaps=... lost=...\n");
    return f == stdout ? 0 : 2;
}

struct dopts {
    const char *port, *png;
    int baud, panels, render, dump, hex, frames, idle_ms, until_end;
    struct cmd_panel_opts pan;
};

static const struct avb_cli_opt dopts_tab[] = {
    CMD_PANEL_OPTS(struct dopts, pan),
    AVB_CLI_STR(struct dopts, port, "--port"),
    AVB_CLI_STR(struct dopts, png, "--png"),
    AVB_CLI_INT(struct dopts, baud, "--baud", 50, 4000000),
    AVB_CLI_INT(struct dopts, panels, "--panels", 1, PROTO_MAX_FACES),
    AVB_CLI_INT(struct dopts, frames, "--frames", 1, 2000000000),
    AVB_CLI_INT(struct dopts, idle_ms, "--idle-ms", 1, 86400000),
    AVB_CLI_SET(struct dopts, render, "--no-render", 0),
    AVB_CLI_SET(struct dopts, dump, "--dump", 1),
    AVB_CLI_SET(struct dopts, hex, "--hex", 1),
    AVB_CLI_SET(struct dopts, until_end, "--until-end", 1),
    { 0 },
};

static int parse(struct dopts *o, int argc, char **argv)
{
    if (avb_cli_parse("display", dopts_tab, o, argc, argv)) return -EINVAL;
    if (!o->port) { fprintf(stderr, "avatarbox display: --port DEVICE is required\n"); return -EINVAL; }
    if (!ser_speed(o->baud)) { fprintf(stderr, "avatarbox display: --baud %d is not a termios rate\n", o->baud); return -EINVAL; }
    return 0;
}

/* The avatar: weights of the wire (u8) onto basis rows, resolved once by name. */
struct avatar {
    struct blend_basis b;
    struct blend_eval e;
    struct pv_ctx c;
    struct pv_view view;
    struct pv_image im;
    int arkit_row[PROTO_ARKIT_N], au_row[PROTO_AU_COUNT];
    struct pv_video *vid;
    struct pv_fb fb;
    uint32_t rendered;
};

static int avatar_open(struct avatar *av, const struct dopts *o, struct avb_arena *a)
{
    char basis[AVB_PATH_MAX];
    int rc = avb_path_find(AVB_PATH_BASIS, o->pan.basis, NULL, basis, sizeof basis, NULL);
    if (!rc) rc = blend_basis_load(a, basis, &av->b);
    if (!rc) rc = blend_eval_init(&av->e, a, &av->b, o->panels);
    if (!rc) rc = pv_ctx_init(&av->c, a, av->b.n_vertices, av->b.triangles, av->b.n_triangles);
    if (!rc) rc = pv_image_init(&av->im, a, o->panels * o->pan.panel.w + ((o->panels * o->pan.panel.w) & 1), o->pan.panel.h + (o->pan.panel.h & 1));
    if (rc) return rc;
    pv_ctx_paint(&av->c, av->b.neutral_mm_q10, av->b.landmarks, av->b.n_landmarks);
    pv_view_fit(&av->view, &av->c, av->b.neutral_mm_q10, o->pan.panel.w, o->pan.panel.h, 0);
    int mapped = 0;
    for (int k = 0; k < PROTO_ARKIT_N; k++) mapped += (av->arkit_row[k] = blend_basis_find(&av->b, proto_arkit_names[k])) >= 0;
    for (int k = 0; k < PROTO_AU_COUNT; k++) {
        int au = atoi(proto_au_names[k] + 2);   /* "AU12_L" -> 12: the basis has bilateral AU targets */
        mapped += (av->au_row[k] = blend_basis_find_au(&av->b, au)) >= 0;
    }
    LOG_I(M, "avatar: %d vertices, %d targets; %d of %d wire weights drive a target", av->b.n_vertices, av->b.n_targets,
          mapped, PROTO_ARKIT_N + PROTO_AU_COUNT);
    av->fb.fd = -1;
    if (o->pan.out && !(av->vid = pv_video_open(o->pan.out, 30, av->im.w, av->im.h))) return -EIO;
    if (o->pan.fb && pv_fb_open(&av->fb, o->pan.fb, o->pan.fb_geom)) return -EIO;
    return 0;
}

static int avatar_render(struct avatar *av, const struct dopts *o, const struct proto_msg *m)
{
    int n = m->h.n_faces < o->panels ? m->h.n_faces : o->panels;
    for (int f = 0; f < n; f++) {
        int16_t *w = blend_eval_weights(&av->e, f);
        memset(w, 0, sizeof *w * (size_t)av->b.n_targets);
        const struct proto_face *x = &m->face[f];
        if (m->h.n_arkit) {
            for (int k = 0; k < PROTO_ARKIT_N; k++)
                if (av->arkit_row[k] >= 0) w[av->arkit_row[k]] = (int16_t)((x->arkit_u8[k] * 32767 + 127) / 255);
        } else {
            for (int k = 0; k < m->h.n_au && k < PROTO_AU_COUNT; k++) {
                if (av->au_row[k] < 0) continue;
                int one_side = proto_au_names[k][4] == '_';   /* AU12_L: half of the bilateral target */
                int v = (x->au_u8[k] * 32767 + 127) / 255 / (one_side ? 2 : 1) + w[av->au_row[k]];
                w[av->au_row[k]] = (int16_t)(v > 32767 ? 32767 : v);
            }
        }
    }
    int rc = blend_eval_faces(&av->e, n > 0 ? n : 1);
    pv_image_fill(&av->im, 60, 64, 72);
    for (int f = 0; f < n && !rc; f++) {
        struct pv_view v = av->view;
        if (!(m->face[f].flags & PROTO_F_NO_POSE)) {
            v.yaw_deg = m->face[f].yaw_cdeg / 100.0f;
            v.pitch_deg = m->face[f].pitch_cdeg / 100.0f;
        }
        rc = pv_render_q10(&av->c, &av->im, f * o->pan.panel.w, 0, o->pan.panel.w, o->pan.panel.h, blend_eval_mesh(&av->e, f), &v);
    }
    if (!rc && av->vid) rc = pv_video_write(av->vid, &av->im);
    if (!rc && av->fb.mem) pv_fb_show(&av->fb, &av->im);
    av->rendered++;
    return rc;
}

static const char *sensor_name(int s)
{
    static const char *const n[] = { "starting", "streaming", "stalled", "gone", "lost" };
    return s >= 0 && s < 5 ? n[s] : "?";
}

static void dump_msg(const struct proto_msg *m)
{
    if (m->h.type == PROTO_T_STATUS) {
        const struct proto_status *s = &m->status;
        printf("S seq=%u t_us=%u fps=%.2f frames=%u dropped=%u link_dropped=%u sensor=%s faults=0x%04x uptime=%us\n",
               m->h.seq, m->h.t_us, s->fps_c / 100.0, s->frames, s->dropped, s->link_dropped, sensor_name(s->sensor),
               s->faults, s->uptime_s);
        return;
    }
    printf("F seq=%u t_us=%u faces=%u", m->h.seq, m->h.t_us, m->h.n_faces);
    for (int i = 0; i < m->h.n_faces; i++) {
        const struct proto_face *f = &m->face[i];
        printf(" [id %u flags 0x%02x yaw %.2f pitch %.2f roll %.2f t %d %d %d mm]", f->id, f->flags, f->yaw_cdeg / 100.0,
               f->pitch_cdeg / 100.0, f->roll_cdeg / 100.0, f->t_mm[0], f->t_mm[1], f->t_mm[2]);
    }
    printf("\n");
}

static void summary(FILE *f, const struct proto_dec *d, uint32_t rendered)
{
    const struct proto_dec_stats *s = &d->st;
    fprintf(f, "display: frames=%u faces=%u status=%u crc=%u cobs=%u overlong=%u bad=%u empty=%u gaps=%u lost=%u bytes=%u rendered=%u\n",
            s->frames, s->faces_frames, s->status_frames, s->crc_errors, s->cobs_errors, s->overlong, s->bad_header, s->empty,
            s->seq_gaps, s->frames_lost, s->bytes, rendered);
}

int cmd_display(int argc, char **argv)
{
    for (int i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) return usage(stdout);
    struct dopts o = { .pan = CMD_PANEL_DEFAULTS, .baud = 921600, .panels = 1, .render = 1 };
    if (parse(&o, argc, argv)) return usage(stderr);
    if (avb_sig_install()) return 1;
    static uint8_t mem[48 << 20];
    static struct avatar av;
    static struct proto_dec d;
    struct avb_arena a;
    avb_arena_init(&a, "display", mem, sizeof mem);
    if (o.render && avatar_open(&av, &o, &a)) return 1;
    proto_dec_init(&d);
    struct ser s;
    ser_init(&s, o.port, o.baud, 0);
    if (ser_open(&s)) { fprintf(stderr, "avatarbox display: cannot open %s\n", o.port); return 1; }
    static struct proto_msg newest;
    uint64_t t0 = avb_now_ns(), last_byte = 0, next_line = t0 + 1000000000ull;
    int have_newest = 0, ended = 0, rc = 0;
    uint8_t buf[4096];
    struct proto_dec_stats prev = d.st;
    while (!avb_sig_stop_requested() && !ended) {
        struct pollfd p[2] = { { s.fd, POLLIN, 0 }, { avb_sig_fd(), POLLIN, 0 } };
        int pr = poll(p, s.fd >= 0 ? 2 : 0, s.fd >= 0 ? 50 : 0);
        if (s.fd < 0) {   /* the line went away (USB-CDC unplugged): try again twice a second */
            struct timespec ts = { 0, 500000000 };
            nanosleep(&ts, NULL);
            if (ser_present(&s)) ser_open(&s);
            continue;
        }
        uint64_t now = avb_now_ns();
        if (pr > 0 && (p[0].revents & (POLLIN | POLLHUP | POLLERR))) {
            ssize_t n = read(s.fd, buf, sizeof buf);
            if ((n < 0 && errno != EAGAIN && errno != EINTR) || (n == 0 && (p[0].revents & POLLHUP))) {
                int e = n < 0 ? errno : EIO;
                LOG_W(M, "%s: %s; reopening when it is back", o.port, n < 0 ? strerror(e) : "hung up");
                ser_close(&s);
                s.last_err = e;
                continue;
            }
            for (ssize_t i = 0; i < n; i++) {
                if (proto_dec_byte(&d, buf[i]) != 1) continue;
                if (o.hex) {
                    printf("P ");
                    for (int k = 0; k < d.payload_len; k++) printf("%02x", d.buf[k]);
                    printf("\n");
                }
                if (o.dump) dump_msg(&d.msg);
                if (d.msg.h.type == PROTO_T_FACES) { newest = d.msg; have_newest = 1; }
                else if (o.until_end && d.msg.status.sensor == PROTO_SENSOR_GONE) ended = 1;
                if (o.frames && d.st.faces_frames >= (uint32_t)o.frames) ended = 1;
            }
            if (n > 0) last_byte = now;
        }
        if (have_newest && o.render) {   /* only the newest frame of what was read is drawn */
            if ((rc = avatar_render(&av, &o, &newest)) != 0) break;
            have_newest = 0;
        }
        if (now >= next_line) {
            if (d.st.crc_errors != prev.crc_errors || d.st.seq_gaps != prev.seq_gaps || d.st.cobs_errors != prev.cobs_errors)
                LOG_W(M, "in the last second: %u CRC errors, %u COBS errors, %u sequence gaps (%u frames lost)",
                      d.st.crc_errors - prev.crc_errors, d.st.cobs_errors - prev.cobs_errors, d.st.seq_gaps - prev.seq_gaps,
                      d.st.frames_lost - prev.frames_lost);
            prev = d.st;
            next_line = now + 1000000000ull;
        }
        if (o.idle_ms > 0 && last_byte && now - last_byte > (uint64_t)o.idle_ms * 1000000ull) break;
    }
    fflush(stdout);
    ser_close(&s);
    if (o.render) {
        if (o.png && av.rendered && pv_png_write(o.png, &av.im)) rc = -EIO;
        pv_video_close(av.vid);
        pv_fb_close(&av.fb);
    }
    summary(stdout, &d, av.rendered);
    if (rc) { fprintf(stderr, "avatarbox display: rendering failed (%s)\n", strerror(-rc)); return 1; }
    return 0;
}
