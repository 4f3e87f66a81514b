/* SPDX-License-Identifier: Apache-2.0 */
/* proto_enc.c — the frame builder of the display protocol (proto_enc.h). */
#include "out/proto_enc.h"

static uint8_t *put16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    return p + 2;
}
static uint8_t *put32(uint8_t *p, uint32_t v)
{
    p = put16(p, (uint16_t)v);
    return put16(p, (uint16_t)(v >> 16));
}

int proto_enc_init(struct proto_enc *e, int n_au, int n_arkit)
{
    if (n_au < 0 || n_au > PROTO_MAX_AU || (n_arkit != 0 && n_arkit != PROTO_ARKIT_N)) return -22;
    e->seq = 0;
    e->n_au = (uint8_t)n_au;
    e->n_arkit = (uint8_t)n_arkit;
    return 0;
}

uint8_t proto_w_u8(int16_t w_q15)
{
    if (w_q15 <= 0) return 0;
    return (uint8_t)(((int32_t)w_q15 * 255 + 16384) >> 15); /* 32767 -> 255, 16384 -> 128 */
}

static uint8_t *header(struct proto_enc *e, uint8_t type, uint32_t t_us, int n_faces, int n_au, int n_arkit)
{
    uint8_t *p = e->payload;
    *p++ = PROTO_VERSION;
    *p++ = type;
    p = put16(p, e->seq++);
    p = put32(p, t_us);
    *p++ = (uint8_t)n_faces;
    *p++ = (uint8_t)n_au;
    *p++ = (uint8_t)n_arkit;
    *p++ = 0;
    return p;
}

size_t proto_frame(uint8_t *p, size_t n, uint8_t *wire)
{
    uint16_t crc = proto_crc16(0xFFFF, p, n);
    p[n] = (uint8_t)(crc >> 8);     /* big-endian: the CRC over payload || crc is then 0 */
    p[n + 1] = (uint8_t)crc;
    size_t w = proto_cobs_encode(p, n + 2, wire);
    wire[w++] = 0;
    return w;
}

size_t proto_enc_faces(struct proto_enc *e, uint32_t t_us, const struct proto_enc_face *f, int n_faces, uint8_t *wire)
{
    if (n_faces < 0) n_faces = 0;
    if (n_faces > PROTO_MAX_FACES) n_faces = PROTO_MAX_FACES;
    uint8_t *p = header(e, PROTO_T_FACES, t_us, n_faces, e->n_au, e->n_arkit);
    for (int i = 0; i < n_faces; i++) {
        const struct proto_enc_face *x = &f[i];
        p = put16(p, x->id);
        *p++ = x->flags;
        p = put16(p, (uint16_t)x->yaw_cdeg);
        p = put16(p, (uint16_t)x->pitch_cdeg);
        p = put16(p, (uint16_t)x->roll_cdeg);
        for (int k = 0; k < 3; k++) p = put16(p, (uint16_t)x->t_mm[k]);
        for (int k = 0; k < e->n_au; k++) *p++ = proto_w_u8(x->au_q15[k]);
        for (int k = 0; k < e->n_arkit; k++) *p++ = proto_w_u8(x->arkit_q15[k]);
    }
    return proto_frame(e->payload, (size_t)(p - e->payload), wire);
}

size_t proto_enc_status(struct proto_enc *e, uint32_t t_us, const struct proto_status *s, uint8_t *wire)
{
    uint8_t *p = header(e, PROTO_T_STATUS, t_us, 0, 0, 0);
    p = put16(p, s->fps_c);
    p = put32(p, s->frames);
    p = put32(p, s->dropped);
    p = put32(p, s->link_dropped);
    *p++ = s->sensor;
    *p++ = 0;
    p = put16(p, s->faults);
    p = put32(p, s->uptime_s);
    return proto_frame(e->payload, (size_t)(p - e->payload), wire);
}
