/* SPDX-License-Identifier: Apache-2.0 */
/* osc.c — OSC 1.0 messages and bundles (osc.h). */
#include "out/osc.h"
#include <stdarg.h>
#include <string.h>

static int put_str(uint8_t *out, size_t cap, size_t *o, const char *s)
{
    size_t n = strlen(s), padded = (n + 4) & ~(size_t)3;   /* at least one NUL, then to 4 */
    if (*o + padded > cap) return -1;
    memcpy(out + *o, s, n);
    memset(out + *o + n, 0, padded - n);
    *o += padded;
    return 0;
}

static int put_be32(uint8_t *out, size_t cap, size_t *o, uint32_t v)
{
    if (*o + 4 > cap) return -1;
    out[*o] = (uint8_t)(v >> 24);
    out[*o + 1] = (uint8_t)(v >> 16);
    out[*o + 2] = (uint8_t)(v >> 8);
    out[*o + 3] = (uint8_t)v;
    *o += 4;
    return 0;
}

int osc_msg(uint8_t *out, size_t cap, const char *addr, const char *tags, ...)
{
    char tt[64];
    size_t nt = strlen(tags), o = 0;
    if (nt + 2 > sizeof tt || addr[0] != '/') return -1;
    tt[0] = ',';
    memcpy(tt + 1, tags, nt + 1);
    if (put_str(out, cap, &o, addr) || put_str(out, cap, &o, tt)) return -1;
    va_list ap;
    va_start(ap, tags);
    int bad = 0;
    for (size_t i = 0; i < nt && !bad; i++) {
        switch (tags[i]) {
        case 'i': bad = put_be32(out, cap, &o, (uint32_t)va_arg(ap, int)); break;
        case 'f': {
            float f = (float)va_arg(ap, double);
            uint32_t u;
            memcpy(&u, &f, 4);
            bad = put_be32(out, cap, &o, u);
            break;
        }
        case 's': bad = put_str(out, cap, &o, va_arg(ap, const char *)); break;
        default: bad = -1;
        }
    }
    va_end(ap);
    return bad ? -1 : (int)o;
}

void osc_bundle_init(struct osc_bundle *b, uint8_t *buf, size_t cap, uint64_t timetag)
{
    b->buf = buf;
    b->cap = cap;
    b->elements = 0;
    memcpy(buf, "#bundle", 8);
    b->len = 8;
    put_be32(buf, cap, &b->len, (uint32_t)(timetag >> 32));
    put_be32(buf, cap, &b->len, (uint32_t)timetag);
}

int osc_bundle_add(struct osc_bundle *b, const uint8_t *msg, size_t n)
{
    if (b->len + 4 + n > b->cap) return -1;
    put_be32(b->buf, b->cap, &b->len, (uint32_t)n);
    memcpy(b->buf + b->len, msg, n);
    b->len += n;
    b->elements++;
    return 0;
}
