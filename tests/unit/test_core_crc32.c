/* SPDX-License-Identifier: Apache-2.0 */
#include "../support/test.h"
#include "core/crc32.h"

/* bitwise reference: one bit at a time, the definition */
static uint32_t crc_bitwise(uint32_t crc, const uint8_t *p, size_t n)
{
    crc = ~crc;
    for (size_t i = 0; i < n; i++) {
        crc ^= p[i];
        for (int k = 0; k < 8; k++) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

TEST(check_value)
{
    CHECK_EQ_INT(avb_crc32(0, "123456789", 9), 0xCBF43926u);
    CHECK_EQ_INT(avb_crc32(0, "", 0), 0);
}

TEST(matches_bitwise_at_every_length_and_alignment_and_chains)
{
    static uint8_t buf[4096 + 8];
    unsigned seed = 7;
    for (size_t i = 0; i < sizeof buf; i++) { seed = seed * 1103515245u + 12345u; buf[i] = (uint8_t)(seed >> 16); }
    int bad = 0;
    for (size_t off = 0; off < 8; off++)
        for (size_t n = 0; n < 300; n++)
            if (avb_crc32(0, buf + off, n) != crc_bitwise(0, buf + off, n)) bad++;
    CHECK_EQ_INT(bad, 0);
    uint32_t whole = avb_crc32(0, buf, 4096), chained = avb_crc32(avb_crc32(0, buf, 1000), buf + 1000, 3096);
    CHECK_EQ_INT(whole, chained);
    CHECK_EQ_INT(whole, crc_bitwise(0, buf, 4096));
}

int main(void)
{
    RUN(check_value);
    RUN(matches_bitwise_at_every_length_and_alignment_and_chains);
    return test_summary();
}
