/* SPDX-License-Identifier: Apache-2.0 */
/* proto_dec.c — streaming decoder of the display protocol (proto_dec.h). Portable C99. */
#include "out/proto_dec.h"

static uint16_t get16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }
static uint32_t get32(const uint8_t *p) { return (uint32_t)get16(p) | ((uint32_t)get16(p + 2) << 16); }

void proto_dec_init(struct proto_dec *d)
{
    uint8_t *b = (uint8_t *)d;
    for (size_t i = 0; i < sizeof *d; i++) b[i] = 0;
}

int proto_parse(const uint8_t *p, size_t n, struct proto_msg *m)
{
    if (n < PROTO_HEADER) return PROTO_E_SHORT;
    struct proto_header *h = &m->h;
    h->version = p[0];
    h->type = p[1];
    h->seq = get16(p + 2);
    h->t_us = get32(p + 4);
    h->n_faces = p[8];
    h->n_au = p[9];
    h->n_arkit = p[10];
    if (h->version != PROTO_VERSION) return PROTO_E_VERSION;
    if (h->type == PROTO_T_STATUS) {
        if (h->n_faces || h->n_au || h->n_arkit) return PROTO_E_COUNTS;
        if (n != PROTO_HEADER + PROTO_STATUS_BODY) return PROTO_E_LENGTH;
        const uint8_t *q = p + PROTO_HEADER;
        struct proto_status *s = &m->status;
        s->fps_c = get16(q);
        s->frames = get32(q + 2);
        s->dropped = get32(q + 6);
        s->link_dropped = get32(q + 10);
        s->sensor = q[14];
        s->faults = get16(q + 16);
        s->uptime_s = get32(q + 18);
        return 0;
    }
    if (h->type != PROTO_T_FACES) return PROTO_E_TYPE;
    if (h->n_faces > PROTO_MAX_FACES || h->n_au > PROTO_MAX_AU || (h->n_arkit != 0 && h->n_arkit != PROTO_ARKIT_N))
        return PROTO_E_COUNTS;
    if (n != proto_faces_payload(h->n_faces, h->n_au, h->n_arkit)) return PROTO_E_LENGTH;
    const uint8_t *q = p + PROTO_HEADER;
    for (int i = 0; i < h->n_faces; i++) {
        struct proto_face *f = &m->face[i];
        f->id = get16(q);
        f->flags = q[2];
        f->yaw_cdeg = (int16_t)get16(q + 3);
        f->pitch_cdeg = (int16_t)get16(q + 5);
        f->roll_cdeg = (int16_t)get16(q + 7);
        for (int k = 0; k < 3; k++) f->t_mm[k] = (int16_t)get16(q + 9 + 2 * k);
        q += PROTO_FACE_FIXED;
        for (int k = 0; k < PROTO_MAX_AU; k++) f->au_u8[k] = k < h->n_au ? q[k] : 0;
        q += h->n_au;
        for (int k = 0; k < PROTO_ARKIT_N; k++) f->arkit_u8[k] = k < h->n_arkit ? q[k] : 0;
        q += h->n_arkit;
    }
    return 0;
}

/* A complete encoded frame is in d->buf[0..len): decode, check, parse. */
static int frame_end(struct proto_dec *d)
{
    if (d->len == 0) { d->st.empty++; return 0; }
    long n = proto_cobs_decode(d->buf, d->len, d->buf, sizeof d->buf);
    if (n < 0) { d->st.cobs_errors++; return 0; }
    if (n < PROTO_HEADER + PROTO_CRC_BYTES || proto_crc16(0xFFFF, d->buf, (size_t)n) != 0) {
        d->st.crc_errors++;
        return 0;
    }
    if (proto_parse(d->buf, (size_t)n - PROTO_CRC_BYTES, &d->msg) != 0) { d->st.bad_header++; return 0; }
    d->payload_len = (uint16_t)(n - PROTO_CRC_BYTES);
    d->st.frames++;
    if (d->msg.h.type == PROTO_T_FACES) d->st.faces_frames++;
    else d->st.status_frames++;
    uint16_t seq = d->msg.h.seq;
    if (d->have_seq && seq != (uint16_t)(d->last_seq + 1)) {
        d->st.seq_gaps++;
        d->st.frames_lost += (uint16_t)(seq - d->last_seq - 1);
    }
    d->have_seq = 1;
    d->last_seq = seq;
    return 1;
}

int proto_dec_byte(struct proto_dec *d, uint8_t b)
{
    d->st.bytes++;
    if (b == 0) {
        int r = 0;
        if (d->overflow) d->st.overlong++;
        else r = frame_end(d);
        d->len = 0;
        d->overflow = 0;
        return r;
    }
    if (d->overflow) return 0;
    if (d->len >= sizeof d->buf - 1) { d->overflow = 1; return 0; }
    d->buf[d->len++] = b;
    return 0;
}
