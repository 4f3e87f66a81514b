/* SPDX-License-Identifier: Apache-2.0 */
/* test_proto.c — the display protocol: CRC-16/CCITT-FALSE check value, COBS against the published
 * examples and random round trips, the test vectors of docs/protocol.md through the encoder and
 * the streaming decoder (`test_proto --print` writes the vector blocks for the document), and the
 * decoder under line faults: random bit flips, dropped bytes, garbage bursts and lost delimiters on
 * a long stream never make it accept a frame that was not sent, and it resyncs at the next frame. */
#include "../support/test.h"
#include "vec.h"
#include "out/proto_dec.h"
#include "out/proto_enc.h"

#define DOC "docs/protocol.md"

static uint32_t rng = 12345;
static uint32_t rnd(void) { rng ^= rng << 13; rng ^= rng >> 17; rng ^= rng << 5; return rng; }

TEST(crc16_ccitt_false_check_value)
{
    CHECK_EQ_INT(proto_crc16(0xFFFF, (const uint8_t *)"123456789", 9), 0x29B1);
    uint8_t m[11] = "123456789";
    m[9] = 0x29; m[10] = 0xB1;          /* appended big-endian: the CRC over both is 0 */
    CHECK_EQ_INT(proto_crc16(0xFFFF, m, 11), 0);
    /* against the bitwise definition on random data */
    for (int t = 0; t < 200; t++) {
        uint8_t b[64];
        int n = (int)(rnd() % 64);
        for (int i = 0; i < n; i++) b[i] = (uint8_t)rnd();
        uint16_t c = 0xFFFF;
        for (int i = 0; i < n; i++) {
            c ^= (uint16_t)(b[i] << 8);
            for (int k = 0; k < 8; k++) c = (uint16_t)(c & 0x8000 ? (c << 1) ^ 0x1021 : c << 1);
        }
        CHECK_EQ_INT(proto_crc16(0xFFFF, b, (size_t)n), c);
    }
}

static int cobs_is(const uint8_t *in, size_t n, const uint8_t *exp, size_t ne)
{
    uint8_t out[600], back[600];
    size_t k = proto_cobs_encode(in, n, out);
    if (k != ne || memcmp(out, exp, ne)) return 0;
    long d = proto_cobs_decode(out, k, back, sizeof back);
    return d == (long)n && !memcmp(back, in, n);
}

TEST(cobs_published_examples_and_round_trips)
{
    /* Cheshire & Baker's encoding, the usual examples */
    CHECK(cobs_is((const uint8_t[]){ 0x00 }, 1, (const uint8_t[]){ 0x01, 0x01 }, 2));
    CHECK(cobs_is((const uint8_t[]){ 0x00, 0x00 }, 2, (const uint8_t[]){ 0x01, 0x01, 0x01 }, 3));
    CHECK(cobs_is((const uint8_t[]){ 0x11, 0x22, 0x00, 0x33 }, 4, (const uint8_t[]){ 0x03, 0x11, 0x22, 0x02, 0x33 }, 5));
    CHECK(cobs_is((const uint8_t[]){ 0x11, 0x22, 0x33, 0x44 }, 4, (const uint8_t[]){ 0x05, 0x11, 0x22, 0x33, 0x44 }, 5));
    CHECK(cobs_is((const uint8_t[]){ 0x11, 0x00, 0x00, 0x00 }, 4, (const uint8_t[]){ 0x02, 0x11, 0x01, 0x01, 0x01 }, 5));
    uint8_t run[300], exp[310];
    for (int i = 0; i < 254; i++) run[i] = (uint8_t)(i + 1);   /* 01..FE: one full block */
    exp[0] = 0xFF;
    memcpy(exp + 1, run, 254);
    exp[255] = 0x01;
    CHECK(cobs_is(run, 254, exp, 256));
    for (int i = 0; i < 255; i++) run[i] = (uint8_t)(i + 1 > 255 ? 1 : i + 1);
    run[254] = 0xFF;   /* 01..FE FF: the 255th byte starts a new block */
    exp[255] = 0x02; exp[256] = 0xFF;
    CHECK(cobs_is(run, 255, exp, 257));
    int bad = 0;
    for (int t = 0; t < 2000; t++) {
        uint8_t in[600], enc[700], dec[700];
        size_t n = rnd() % 600;
        for (size_t i = 0; i < n; i++) in[i] = (rnd() & 3) ? (uint8_t)rnd() : 0;
        size_t k = proto_cobs_encode(in, n, enc);
        bad += k > PROTO_COBS_MAX(n) || memchr(enc, 0, k) != NULL;
        bad += proto_cobs_decode(enc, k, dec, sizeof dec) != (long)n || memcmp(dec, in, n);
    }
    CHECK_EQ_INT(bad, 0);
    uint8_t trunc[] = { 0x05, 0x11, 0x22 };   /* a code pointing past the end */
    uint8_t out[8];
    CHECK_EQ_INT(proto_cobs_decode(trunc, 3, out, sizeof out), -1);
}

/* ---- the vectors: fixed inputs, the document holds what they encode to ---- */
static struct proto_enc_face vf[4];

static size_t vec_build(const char *name, uint8_t *payload, size_t *np, uint8_t *wire)
{
    struct proto_enc e;
    memset(vf, 0, sizeof vf);
    if (!strcmp(name, "faces-empty")) {
        proto_enc_init(&e, PROTO_AU_COUNT, 0);
        size_t n = proto_enc_faces(&e, 1000000, vf, 0, wire);
        *np = PROTO_HEADER;
        memcpy(payload, e.payload, *np);
        return n;
    }
    if (!strcmp(name, "faces-one") || !strcmp(name, "faces-arkit")) {
        int ark = !strcmp(name, "faces-arkit");
        int nf = ark ? 3 : 1;
        proto_enc_init(&e, PROTO_AU_COUNT, ark ? PROTO_ARKIT_N : 0);
        e.seq = ark ? 300 : 1;
        for (int i = 0; i < nf; i++) {
            vf[i] = (struct proto_enc_face){ .id = (uint16_t)(1 + i * 7), .flags = (uint8_t)(i ? 0x40 : 0x64),
                                             .yaw_cdeg = (int16_t)(-625 + 1000 * i), .pitch_cdeg = 367, .roll_cdeg = 296,
                                             .t_mm = { (int16_t)(-74 + 250 * i), -202, (int16_t)(901 + 100 * i) } };
            for (int k = 0; k < PROTO_AU_COUNT; k++) vf[i].au_q15[k] = (int16_t)(k * 1100 + i * 3000 > 32767 ? 32767 : k * 1100 + i * 3000);
            for (int k = 0; k < PROTO_ARKIT_N; k++) vf[i].arkit_q15[k] = (int16_t)(k * 630 % 32768);
        }
        size_t n = proto_enc_faces(&e, ark ? 0xFFFFF000u : 1033333, vf, nf, wire);
        *np = proto_faces_payload(nf, PROTO_AU_COUNT, ark ? PROTO_ARKIT_N : 0);
        memcpy(payload, e.payload, *np);
        return n;
    }
    if (!strcmp(name, "status")) {
        proto_enc_init(&e, PROTO_AU_COUNT, 0);
        e.seq = 7;
        struct proto_status s = { 2995, 210, 2, 0, PROTO_SENSOR_STREAMING, PROTO_FAULT_BEHIND, 7 };
        size_t n = proto_enc_status(&e, 7000000, &s, wire);
        *np = PROTO_HEADER + PROTO_STATUS_BODY;
        memcpy(payload, e.payload, *np);
        return n;
    }
    return 0;
}
static const char *const vec_names[] = { "faces-empty", "faces-one", "status", "faces-arkit" };
#define N_VEC 4

static void print_hex(const char *key, const uint8_t *p, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        if (i % 24 == 0) printf(i ? "\n        " : "%-7s ", key);
        printf("%02x%s", p[i], (i % 24 == 23 || i + 1 == n) ? "" : " ");
    }
    printf("\n");
}

static int decode_all(const uint8_t *w, size_t n, struct proto_msg *m, struct proto_dec *d)
{
    int got = 0;
    proto_dec_init(d);
    for (size_t i = 0; i < n; i++)
        if (proto_dec_byte(d, w[i]) == 1) { *m = d->msg; got++; }
    return got;
}

static int print_vectors(void)
{
    static struct proto_dec d;
    for (int v = 0; v < N_VEC; v++) {
        uint8_t p[VEC_BYTES], w[VEC_BYTES];
        size_t np, nw = vec_build(vec_names[v], p, &np, w);
        struct proto_msg m;
        char fields[2048];
        decode_all(w, nw, &m, &d);
        vec_fields(&m, fields, sizeof fields);
        printf("vector %s\n", vec_names[v]);
        print_hex("payload", p, np);
        uint16_t c = proto_crc16(0xFFFF, p, np);
        printf("crc     %02x %02x\n", c >> 8, c & 0xFF);
        print_hex("wire", w, nw);
        for (char *l = strtok(fields, "\n"); l; l = strtok(NULL, "\n")) printf("fields  %s\n", l);
        printf("end\n\n");
    }
    return 0;
}

TEST(document_vectors_encode_and_decode)
{
    static struct vec v[VEC_MAX];
    static struct proto_dec d;
    int n = vec_load(DOC, v, VEC_MAX);
    if (n < 0) { CHECK(!"docs/protocol.md missing or a vector line is malformed"); return; }
    CHECK_EQ_INT(n, N_VEC);
    for (int i = 0; i < n; i++) {
        uint8_t p[VEC_BYTES], w[VEC_BYTES];
        size_t np, nw = vec_build(v[i].name, p, &np, w);
        CHECK(nw > 0);
        NOTE("vector %s: payload %zu bytes, wire %zu bytes", v[i].name, np, nw);
        CHECK_EQ_INT(np, v[i].n_payload);
        CHECK(!memcmp(p, v[i].payload, np));
        CHECK_EQ_INT(nw, v[i].n_wire);
        CHECK(!memcmp(w, v[i].wire, nw));
        uint16_t crc = proto_crc16(0xFFFF, p, np);
        struct proto_msg m;
        CHECK_EQ_INT(decode_all(v[i].wire, (size_t)v[i].n_wire, &m, &d), 1);
        CHECK_EQ_INT(d.payload_len, np);
        CHECK_EQ_INT((d.buf[np] << 8) | d.buf[np + 1], crc);
        char fields[2048];
        vec_fields(&m, fields, sizeof fields);
        CHECK(!strcmp(fields, v[i].fields));
        if (strcmp(fields, v[i].fields)) NOTE("decoded:\n%sdocument:\n%s", fields, v[i].fields);
    }
}

TEST(weights_q15_to_u8_and_fields)
{
    CHECK_EQ_INT(proto_w_u8(32767), 255);
    CHECK_EQ_INT(proto_w_u8(16384), 128);
    CHECK_EQ_INT(proto_w_u8(0), 0);
    CHECK_EQ_INT(proto_w_u8(-5), 0);
    CHECK_EQ_INT(proto_w_u8(64), 0);     /* 0.00195 * 255 = 0.498 -> 0 */
    CHECK_EQ_INT(proto_w_u8(65), 1);
    int worst = 0;
    for (int q = 0; q <= 32767; q++) {   /* against round(q / 32767 * 255): off by at most one step */
        int ref = (int)floor(q / 32767.0 * 255 + 0.5), d = abs(ref - proto_w_u8((int16_t)q));
        if (d > worst) worst = d;
    }
    CHECK(worst <= 1);
    CHECK_EQ_INT(PROTO_AU_COUNT, 30);
    CHECK_EQ_INT(PROTO_ARKIT_COUNT, 52);
    CHECK(!strcmp(proto_arkit_names[0], "eyeBlinkLeft") && !strcmp(proto_arkit_names[51], "tongueOut"));
    CHECK_EQ_INT(PROTO_MAX_WIRE, 413);
}

/* A long stream of real frames through a line that flips bits, drops bytes, inserts garbage and
 * loses delimiters: every accepted frame is one that was sent, and after a clean frame boundary
 * the decoder is in step again. */
TEST(decoder_never_accepts_a_wrong_frame_under_faults)
{
    static struct proto_enc e;
    static struct proto_dec d;
    static uint8_t sent[4096][PROTO_MAX_PAYLOAD + 2];
    static uint16_t sent_len[4096];
    static uint8_t line[PROTO_MAX_WIRE * 4];
    proto_enc_init(&e, PROTO_AU_COUNT, PROTO_ARKIT_N);
    proto_dec_init(&d);
    int frames = 40000, wrong = 0, faults = 0, damaged = 0, accepted = 0;
    int kinds[5] = { 0 };
    for (int fr = 0; fr < frames; fr++) {
        struct proto_enc_face f[4];
        memset(f, 0, sizeof f);
        int nf = (int)(rnd() % 5);
        for (int i = 0; i < nf; i++) {
            f[i].id = (uint16_t)rnd();
            f[i].flags = (uint8_t)rnd();
            f[i].yaw_cdeg = (int16_t)rnd();
            for (int k = 0; k < PROTO_AU_COUNT; k++) f[i].au_q15[k] = (int16_t)(rnd() & 0x7FFF);
            for (int k = 0; k < PROTO_ARKIT_N; k++) f[i].arkit_q15[k] = (rnd() & 1) ? 0 : (int16_t)(rnd() & 0x7FFF);
        }
        size_t nw = fr % 30 == 29 ? proto_enc_status(&e, (uint32_t)fr, &(struct proto_status){ 0 }, line)
                                  : proto_enc_faces(&e, (uint32_t)fr, f, nf, line);
        uint16_t seq = (uint16_t)(e.seq - 1);
        long pl = proto_cobs_decode(line, nw - 1, sent[seq % 4096], sizeof sent[0]);
        sent_len[seq % 4096] = (uint16_t)(pl - 2);
        /* one frame in ten gets a fault */
        if (rnd() % 10 == 0) {
            int k = (int)(rnd() % 5);
            kinds[k]++;
            faults++;
            damaged++;
            size_t at = rnd() % nw;
            if (k == 0) line[at] ^= (uint8_t)(1u << (rnd() % 8));            /* one bit */
            else if (k == 1) { for (int b = 0; b < 3; b++) line[rnd() % nw] ^= (uint8_t)(1u << (rnd() % 8)); } /* three bits */
            else if (k == 2) { memmove(line + at, line + at + 1, nw - at - 1); nw--; }    /* a byte lost */
            else if (k == 3) {                                                       /* a garbage burst */
                size_t g = 1 + rnd() % 40;
                memmove(line + at + g, line + at, nw - at);
                for (size_t i = 0; i < g; i++) line[at + i] = (uint8_t)rnd();
                nw += g;
            } else { line[nw - 1] = (uint8_t)(1 + rnd() % 255); }             /* the delimiter lost */
        }
        for (size_t i = 0; i < nw; i++) {
            if (proto_dec_byte(&d, line[i]) != 1) continue;
            accepted++;
            uint16_t s = d.msg.h.seq;
            if (d.payload_len != sent_len[s % 4096] || memcmp(d.buf, sent[s % 4096], d.payload_len)) wrong++;
        }
    }
    NOTE("%d frames, %d with a fault (bit %d, 3 bits %d, byte lost %d, garbage %d, delimiter lost %d): accepted %d, "
         "CRC errors %u, COBS errors %u, bad header %u, overlong %u, gaps %u (%u frames lost), wrong accepted %d",
         frames, faults, kinds[0], kinds[1], kinds[2], kinds[3], kinds[4], accepted, d.st.crc_errors, d.st.cobs_errors,
         d.st.bad_header, d.st.overlong, d.st.seq_gaps, d.st.frames_lost, wrong);
    CHECK_EQ_INT(wrong, 0);
    /* each fault costs its frame and at most the next one (a lost delimiter merges two) */
    CHECK(accepted >= frames - 2 * damaged);
    CHECK(accepted <= frames);
    CHECK(d.st.frames_lost <= (uint32_t)(frames - accepted) && d.st.frames_lost + 2 >= (uint32_t)(frames - accepted));
    CHECK(d.st.crc_errors + d.st.cobs_errors + d.st.bad_header + d.st.overlong > 0);
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--print")) return print_vectors();
    RUN(crc16_ccitt_false_check_value);
    RUN(cobs_published_examples_and_round_trips);
    RUN(weights_q15_to_u8_and_fields);
    RUN(document_vectors_encode_and_decode);
    RUN(decoder_never_accepts_a_wrong_frame_under_faults);
    return test_summary();
}
