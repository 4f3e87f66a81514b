/* SPDX-License-Identifier: Apache-2.0 */
/* test_proto_portable.c — the vectors of docs/protocol.md through the decoder sources compiled as a
 * controller compiles them (portable/proto_portable.c: freestanding C99, pedantic, no libc, and
 * without module out): the same fields come out as the document shows and as the host build gives. */
#include "../support/test.h"
#include "vec.h"
#include "out/proto_dec.h"

TEST(document_vectors_decode_with_the_portable_build)
{
    static struct vec v[VEC_MAX];
    static struct proto_dec d;
    int n = vec_load("docs/protocol.md", v, VEC_MAX);
    if (n < 0) { CHECK(!"docs/protocol.md missing or malformed"); return; }
    CHECK(n >= 4);
    for (int i = 0; i < n; i++) {
        proto_dec_init(&d);
        int got = 0;
        char fields[2048] = "";
        for (int k = 0; k < v[i].n_wire; k++)
            if (proto_dec_byte(&d, v[i].wire[k]) == 1) { got++; vec_fields(&d.msg, fields, sizeof fields); }
        CHECK_EQ_INT(got, 1);
        CHECK(!strcmp(fields, v[i].fields));
        CHECK_EQ_INT(d.payload_len, v[i].n_payload);
        CHECK(!memcmp(d.buf, v[i].payload, (size_t)v[i].n_payload));
        /* every single-bit flip of the frame is refused */
        int accepted = 0;
        for (int k = 0; k < v[i].n_wire - 1; k++)
            for (int b = 0; b < 8; b++) {
                proto_dec_init(&d);
                for (int j = 0; j < v[i].n_wire; j++) {
                    unsigned char c = v[i].wire[j];
                    if (j == k) c ^= (unsigned char)(1u << b);
                    accepted += proto_dec_byte(&d, c) == 1;
                }
            }
        NOTE("vector %s: decoded; %d single-bit flips all refused: %s", v[i].name, (v[i].n_wire - 1) * 8, accepted ? "no" : "yes");
        CHECK_EQ_INT(accepted, 0);
    }
}

int main(void)
{
    RUN(document_vectors_decode_with_the_portable_build);
    return test_summary();
}
