/* SPDX-License-Identifier: Apache-2.0 */
/* test_blend_basis.c — the basis blob: CRC, round trip, every load-time check with its message. */
#include <errno.h>
#include <stdint.h>
#include <unistd.h>
#include "blend_fixture.h"
#include "core/log.h"

TEST(crc32_check_value)
{
    CHECK_EQ_INT(avb_crc32(0, "123456789", 9), 0xCBF43926u);
    CHECK_EQ_INT(avb_crc32(avb_crc32(0, "1234", 4), "56789", 5), 0xCBF43926u);   /* continues */
    CHECK_EQ_INT(avb_crc32(0, "", 0), 0);
}

TEST(round_trip)
{
    NEED_FIXTURE();
    CHECK_EQ_INT(fix_basis.n_vertices, 468);
    CHECK_EQ_INT(fix_basis.n_triangles, 852);
    CHECK_EQ_INT(fix_basis.n_landmarks, 68);
    CHECK_EQ_INT(fix_basis.n_targets, fix_res->nt);
    CHECK_EQ_INT(fix_len, blend_blob_size(468, fix_res->nt, 852, 68));
    for (int t = 0; t < fix_res->nt; t++) CHECK(!strcmp(fix_basis.names[t], fix_res->t[t].name));
    CHECK_EQ_INT(fix_basis.landmarks[8], 152);
    CHECK_EQ_INT(fix_basis.neutral_mm_q10[152 * 3 + 1], lrint(fix_mesh.v[152][1] * 1024));
    int t = blend_basis_find(&fix_basis, "jawOpen");
    CHECK(t >= 0);
    if (t >= 0) CHECK_EQ_INT(fix_basis.dv_mm_q10[(t * 468 + 152) * 3 + 1], lrint(fix_res->u[t][152][1] * 1024));
    CHECK_EQ_INT(blend_basis_find_au(&fix_basis, 26), blend_basis_find(&fix_basis, "AU26"));
    CHECK_EQ_INT(blend_basis_find_au(&fix_basis, 99), -ENOENT);
    CHECK_EQ_INT(blend_basis_find(&fix_basis, "nope"), -ENOENT);
    CHECK_EQ_INT(fix_basis.meta[blend_basis_find(&fix_basis, "mouthSmileLeft")].side, BLEND_SIDE_LEFT);
}

/* Corrupts a copy of the blob at off (xor), parses, expects rc and a message containing want. */
static void expect_bad(size_t off, uint8_t x, size_t len, int rc, const char *want)
{
    static uint8_t copy[1 << 20] __attribute__((aligned(8)));
    struct blend_basis b;
    memcpy(copy, fix_blob, fix_len);
    if (off < fix_len) copy[off] ^= x;
    fix_log[0] = 0;
    avb_log_set_sink(fix_sink, NULL);
    int got = blend_basis_parse(copy, len, "x.avbs", &b);
    avb_log_set_sink(NULL, NULL);
    CHECK_EQ_INT(got, rc);
    if (!strstr(fix_log, want) || !strstr(fix_log, "x.avbs")) {
        NOTE("offset %zu: log '%s' lacks '%s'", off, fix_log, want);
        CHECK(0);
    }
}

/* Re-computes the CRC after a payload edit, so a check behind the CRC is reached. */
static void expect_bad_payload(size_t off, const void *bytes, size_t n, const char *want)
{
    static uint8_t copy[1 << 20] __attribute__((aligned(8)));
    struct blend_basis b;
    memcpy(copy, fix_blob, fix_len);
    memcpy(copy + off, bytes, n);
    uint32_t crc = avb_crc32(0, copy + BLEND_HEADER_SIZE, fix_len - BLEND_HEADER_SIZE);
    memcpy(copy + 20, &crc, 4);
    fix_log[0] = 0;
    avb_log_set_sink(fix_sink, NULL);
    CHECK_EQ_INT(blend_basis_parse(copy, fix_len, "x.avbs", &b), -EINVAL);
    avb_log_set_sink(NULL, NULL);
    if (!strstr(fix_log, want)) { NOTE("log '%s' lacks '%s'", fix_log, want); CHECK(0); }
}

TEST(load_checks)
{
    NEED_FIXTURE();
    expect_bad(0, 0, 10, -EINVAL, "shorter than");
    expect_bad(0, 0xff, fix_len, -EINVAL, "magic");
    expect_bad(4, 0x02, fix_len, -EINVAL, "version 3");
    expect_bad(6, 0x01, fix_len, -EINVAL, "header_size");
    expect_bad(10, 0x40, fix_len, -EOVERFLOW, "n_targets");
    expect_bad(14, 0x01, fix_len, -EINVAL, "mm_q10");
    expect_bad(0, 0, fix_len - 2, -EINVAL, "need");
    expect_bad(28, 0x01, fix_len, -EINVAL, "reserved");
    expect_bad(fix_len - 1, 0x01, fix_len, -EINVAL, "CRC");
    expect_bad(BLEND_HEADER_SIZE + 40, 0x01, fix_len, -EINVAL, "CRC");
    /* behind the CRC: names, meta, triangle and landmark indices */
    expect_bad_payload(BLEND_HEADER_SIZE + BLEND_NAME_LEN, "AU1", 4, "both named 'AU1'");
    expect_bad_payload(BLEND_HEADER_SIZE, "\x01", 1, "non-printable");
    expect_bad_payload(BLEND_HEADER_SIZE, "", 1, "empty");
    size_t meta = BLEND_HEADER_SIZE + (size_t)fix_basis.n_targets * BLEND_NAME_LEN;
    expect_bad_payload(meta, "\x07", 1, "set 7");
    size_t tri = meta + (size_t)fix_basis.n_targets * 4 + 468 * 12;
    expect_bad_payload(tri, "\xff\x01", 2, "vertex index 511");
    expect_bad_payload(tri + 852 * 6, "\x00\x02", 2, "landmark 0");
}

TEST(load_file)
{
    NEED_FIXTURE();
    static uint8_t mem[1 << 20];
    struct avb_arena a;
    struct blend_basis b;
    char path[] = "/tmp/avb_basis_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd < 0) return;
    CHECK_EQ_INT(write(fd, fix_blob, fix_len), (long long)fix_len);
    close(fd);
    avb_arena_init(&a, "t", mem, sizeof mem);
    CHECK_EQ_INT(blend_basis_load(&a, path, &b), 0);
    CHECK_EQ_INT(b.n_targets, fix_basis.n_targets);
    CHECK(!memcmp(b.dv_mm_q10, fix_basis.dv_mm_q10, (size_t)b.n_targets * 468 * 6));
    unlink(path);
    avb_log_set_sink(fix_sink, NULL);
    CHECK_EQ_INT(blend_basis_load(&a, path, &b), -ENOENT);
    avb_log_set_sink(NULL, NULL);
    CHECK(strstr(fix_log, path) != NULL);
    /* the arena is too small: -ENOMEM, not a crash */
    static uint8_t small[1024];
    avb_arena_init(&a, "small", small, sizeof small);
    strcpy(path, "/tmp/avb_basis_XXXXXX");
    fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd < 0) return;
    CHECK_EQ_INT(write(fd, fix_blob, fix_len), (long long)fix_len);
    close(fd);
    avb_log_set_sink(fix_sink, NULL);
    CHECK_EQ_INT(blend_basis_load(&a, path, &b), -ENOMEM);
    avb_log_set_sink(NULL, NULL);
    unlink(path);
}

int main(void)
{
    RUN(crc32_check_value);
    RUN(round_trip);
    RUN(load_checks);
    RUN(load_file);
    return test_summary();
}
