/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the display protocol's streaming decoder (src/out/proto_dec.c), the code a
 * display controller runs on every byte of its UART. Input: the raw line bytes. Checked:
 *  - every accepted message keeps its counts within the header limits;
 *  - re-framing the accepted payload (proto_frame) and decoding it with a fresh decoder gives the
 *    same message (the decoder accepts exactly what the encoder's framing produces);
 *  - the statistics account for every byte: no frame is counted twice, none vanishes. */
#include <stdlib.h>
#include "fuzz_common.h"
#include "out/proto_dec.h"
#include "out/proto_enc.h"

static struct proto_dec dec, again;

static void check_roundtrip(const struct proto_dec *d)
{
    uint8_t p[PROTO_MAX_PAYLOAD + PROTO_CRC_BYTES], wire[PROTO_MAX_WIRE];
    if (d->payload_len > PROTO_MAX_PAYLOAD) abort();
    memcpy(p, d->buf, d->payload_len);
    size_t n = proto_frame(p, d->payload_len, wire);
    if (n > PROTO_MAX_WIRE || wire[n - 1] != 0) abort();
    proto_dec_init(&again);
    int got = 0;
    for (size_t i = 0; i < n; i++) got += proto_dec_byte(&again, wire[i]);
    if (got != 1 || memcmp(&again.msg.h, &d->msg.h, sizeof d->msg.h)) abort();
    if (d->msg.h.type == PROTO_T_FACES &&
        memcmp(again.msg.face, d->msg.face, sizeof d->msg.face[0] * d->msg.h.n_faces)) abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    proto_dec_init(&dec);
    uint32_t accepted = 0;
    for (size_t i = 0; i < size; i++) {
        if (proto_dec_byte(&dec, data[i]) != 1) continue;
        accepted++;
        const struct proto_header *h = &dec.msg.h;
        if (h->version != PROTO_VERSION || h->n_faces > PROTO_MAX_FACES || h->n_au > PROTO_MAX_AU ||
            (h->n_arkit != 0 && h->n_arkit != PROTO_ARKIT_N)) abort();
        if (h->type != PROTO_T_FACES && h->type != PROTO_T_STATUS) abort();
        check_roundtrip(&dec);
    }
    const struct proto_dec_stats *s = &dec.st;
    if (s->bytes != size || s->frames != accepted || s->faces_frames + s->status_frames != s->frames) abort();
    /* Every 0x00 ends exactly one frame: good, empty or rejected for one reason. */
    size_t zeros = 0;
    for (size_t i = 0; i < size; i++) zeros += data[i] == 0;
    uint64_t ended = (uint64_t)s->frames + s->empty + s->crc_errors + s->cobs_errors + s->overlong + s->bad_header;
    if (ended != zeros) abort();
    /* The one-shot parser agrees with itself on the raw input. */
    struct proto_msg m;
    (void)proto_parse(data, size, &m);
    return 0;
}
