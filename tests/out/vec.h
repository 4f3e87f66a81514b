/* SPDX-License-Identifier: Apache-2.0 */
/* vec.h — the protocol test vectors of docs/protocol.md: reading them from the document and
 * printing a decoded message as the "fields" lines the document shows. Used by the host test
 * (encoder and decoder of module out) and by the portable-decoder test (decoder sources compiled
 * as freestanding C99), so the document, the encoder and both decoder builds cannot drift apart. */
#ifndef AVB_TEST_VEC_H
#define AVB_TEST_VEC_H
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "out/proto.h"

#define VEC_MAX 16
#define VEC_BYTES 1024
struct vec {
    char name[48];
    unsigned char payload[VEC_BYTES], wire[VEC_BYTES];
    int n_payload, n_wire;
    char fields[2048];
};

static int vec_hex(const char *s, unsigned char *out, int *n)
{
    while (*s) {
        while (*s == ' ' || *s == '\t') s++;
        if (!*s || *s == '\n') break;
        unsigned v;
        if (sscanf(s, "%2x", &v) != 1 || *n >= VEC_BYTES) return -1;
        out[(*n)++] = (unsigned char)v;
        s += 2;
    }
    return 0;
}

/* Reads every "vector NAME" ... "end" block of the document. Returns the count or -1. */
static int vec_load(const char *path, struct vec *v, int max)
{
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    char line[2048];
    int n = -1, key = 0;   /* 1 payload, 2 wire, 3 fields */
    while (fgets(line, sizeof line, f)) {
        if (!strncmp(line, "vector ", 7)) {
            if (n + 1 >= max) break;
            n++;
            memset(&v[n], 0, sizeof v[n]);
            sscanf(line + 7, "%47s", v[n].name);
            key = 0;
            continue;
        }
        if (n < 0) continue;
        if (!strncmp(line, "end", 3)) { key = 0; continue; }
        const char *rest = line;
        if (!strncmp(line, "payload ", 8)) { key = 1; rest = line + 8; }
        else if (!strncmp(line, "wire ", 5)) { key = 2; rest = line + 5; }
        else if (!strncmp(line, "fields ", 7)) { key = 3; rest = line + 7; }
        else if (line[0] != ' ' || !key) { key = 0; continue; }
        if (key == 1 && vec_hex(rest, v[n].payload, &v[n].n_payload)) { fclose(f); return -1; }
        if (key == 2 && vec_hex(rest, v[n].wire, &v[n].n_wire)) { fclose(f); return -1; }
        if (key == 3) {
            while (*rest == ' ') rest++;
            strncat(v[n].fields, rest, sizeof v[n].fields - strlen(v[n].fields) - 1);
        }
    }
    fclose(f);
    return n + 1;
}

/* The decoded message as the document's "fields" lines (one line per face). */
static void vec_fields(const struct proto_msg *m, char *out, size_t cap)
{
    size_t o = 0;
#define P(...) do { int k_ = snprintf(out + o, cap - o, __VA_ARGS__); if (k_ > 0) o += (size_t)k_; if (o >= cap) return; } while (0)
    P("type=%u seq=%u t_us=%u faces=%u au=%u arkit=%u\n", m->h.type, m->h.seq, m->h.t_us, m->h.n_faces, m->h.n_au, m->h.n_arkit);
    if (m->h.type == PROTO_T_STATUS) {
        const struct proto_status *s = &m->status;
        P("fps_c=%u frames=%u dropped=%u link_dropped=%u sensor=%u faults=0x%04x uptime_s=%u\n", s->fps_c, s->frames,
          s->dropped, s->link_dropped, s->sensor, s->faults, s->uptime_s);
        return;
    }
    for (int i = 0; i < m->h.n_faces; i++) {
        const struct proto_face *f = &m->face[i];
        P("id=%u flags=0x%02x ypr_cdeg=%d,%d,%d t_mm=%d,%d,%d au=", f->id, f->flags, f->yaw_cdeg, f->pitch_cdeg,
          f->roll_cdeg, f->t_mm[0], f->t_mm[1], f->t_mm[2]);
        for (int k = 0; k < m->h.n_au; k++) P("%s%u", k ? "," : "", f->au_u8[k]);
        if (m->h.n_arkit) {
            P(" arkit=");
            for (int k = 0; k < m->h.n_arkit; k++) P("%s%u", k ? "," : "", f->arkit_u8[k]);
        }
        P("\n");
    }
#undef P
}
#endif
