/* SPDX-License-Identifier: Apache-2.0 */
/* test_cap_frames.c — 11-bit packing against a bit-by-bit reference, GRBG re-mosaicking, and the
 * frame-file sequences of `avatarbox synth` (raw, fakenect PGM/PPM, lists, directories, INDEX.txt)
 * including the error messages for bad files. */
#include <errno.h>
#include <sys/stat.h>

#include "../support/test.h"
#include "cap_test_util.h"
#include "capture/cap_frames.h"

#define NPIX (640 * 480)
static uint16_t px[NPIX], px2[NPIX];
static uint8_t packed[CAP_DEPTH_FRAME_BYTES], ref[CAP_DEPTH_FRAME_BYTES], frame[CAP_DEPTH_FRAME_BYTES];
static uint8_t rgb[NPIX * 3], bayer[NPIX];

static uint32_t lcg(uint32_t *s) { *s = *s * 1664525u + 1013904223u; return *s >> 8; }

TEST(pack11_matches_bitwise_reference_and_round_trips)
{
    uint32_t s = 12345;
    for (size_t i = 0; i < NPIX; i++) px[i] = (uint16_t)(lcg(&s) % 2048);
    px[0] = 2047; px[1] = 0; px[NPIX - 1] = 2047;
    cap_depth_pack11(px, packed);
    memset(ref, 0, sizeof ref);
    size_t bit = 0;
    for (size_t i = 0; i < NPIX; i++)
        for (int b = 10; b >= 0; b--, bit++)
            if (px[i] >> b & 1) ref[bit / 8] |= (uint8_t)(0x80 >> (bit % 8));
    CHECK(!memcmp(packed, ref, sizeof ref));
    CHECK_EQ_INT(packed[0], 0xFF);   /* 2047 then 0: 11111111 111 00000 ... */
    CHECK_EQ_INT(packed[1], 0xE0);
    cap_depth_unpack11(packed, px2);
    CHECK(!memcmp(px, px2, sizeof px));
}

TEST(rgb_to_bayer_keeps_each_sites_colour_grbg)
{
    for (size_t i = 0; i < NPIX; i++) { rgb[3 * i] = (uint8_t)(i); rgb[3 * i + 1] = (uint8_t)(i + 85); rgb[3 * i + 2] = (uint8_t)(i + 170); }
    cap_rgb_to_bayer(rgb, bayer);
    CHECK_EQ_INT(bayer[0], rgb[1]);                 /* (0,0) G */
    CHECK_EQ_INT(bayer[1], rgb[3 * 1 + 0]);         /* (1,0) R */
    CHECK_EQ_INT(bayer[640], rgb[3 * 640 + 2]);     /* (0,1) B */
    CHECK_EQ_INT(bayer[641], rgb[3 * 641 + 1]);     /* (1,1) G */
    int bad = 0;
    for (int y = 0; y < 480; y++)
        for (int x = 0; x < 640; x++) {
            int c = (y % 2 == 0) ? (x % 2 == 0 ? 1 : 0) : (x % 2 == 0 ? 2 : 1);
            bad += bayer[y * 640 + x] != rgb[(y * 640 + x) * 3 + c];
        }
    CHECK_EQ_INT(bad, 0);
}

static void write_file(const char *path, const char *hdr, const void *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (hdr) fputs(hdr, f);
    fwrite(data, 1, n, f);
    fclose(f);
}

TEST(fakenect_pgm_ppm_and_raw_files_load)
{
    for (size_t i = 0; i < NPIX; i++) px[i] = (uint16_t)((i * 7) % 2048);
    write_file(t_path("d-1.pgm"), "P5 640 480 65535\n", px, sizeof px);
    struct cap_frame_seq *q;
    CHECK_EQ_INT(cap_frame_seq_open(t_path("d-1.pgm"), CAP_FRAMES_DEPTH, &q), 0);
    CHECK_EQ_INT(cap_frame_seq_count(q), 1);
    CHECK_EQ_INT(cap_frame_seq_load(q, 5, frame), 0); /* index wraps onto the only file */
    cap_depth_pack11(px, packed);
    CHECK(!memcmp(frame, packed, CAP_DEPTH_FRAME_BYTES));
    cap_frame_seq_close(q);

    write_file(t_path("packed.raw"), NULL, packed, sizeof packed);
    CHECK_EQ_INT(cap_frame_seq_open(t_path("packed.raw"), CAP_FRAMES_DEPTH, &q), 0);
    memset(frame, 0, sizeof frame);
    CHECK_EQ_INT(cap_frame_seq_load(q, 0, frame), 0);
    CHECK(!memcmp(frame, packed, CAP_DEPTH_FRAME_BYTES));
    cap_frame_seq_close(q);

    for (size_t i = 0; i < sizeof rgb; i++) rgb[i] = (uint8_t)(i * 3 + 1);
    write_file(t_path("r-1.ppm"), "P6\n# comment\n640 480\n255\n", rgb, sizeof rgb);
    CHECK_EQ_INT(cap_frame_seq_open(t_path("r-1.ppm"), CAP_FRAMES_RGB, &q), 0);
    CHECK_EQ_INT(cap_frame_seq_load(q, 0, frame), 0);
    cap_rgb_to_bayer(rgb, bayer);
    CHECK(!memcmp(frame, bayer, CAP_BAYER_FRAME_BYTES));
    cap_frame_seq_close(q);

    write_file(t_path("b.raw"), NULL, bayer, sizeof bayer);
    CHECK_EQ_INT(cap_frame_seq_open(t_path("b.raw"), CAP_FRAMES_BAYER, &q), 0);
    memset(frame, 0, sizeof frame);
    CHECK_EQ_INT(cap_frame_seq_load(q, 0, frame), 0);
    CHECK(!memcmp(frame, bayer, CAP_BAYER_FRAME_BYTES));
    cap_frame_seq_close(q);
}

TEST(sequences_lists_directories_and_fakenect_index)
{
    char dir[300], cmd[700];
    snprintf(dir, sizeof dir, "%s/seq", t_dir);
    mkdir(dir, 0755);
    for (int k = 0; k < 3; k++) {
        memset(bayer, 10 * k + 1, sizeof bayer);
        char n[400];
        snprintf(n, sizeof n, "%s/f%d.raw", dir, 2 - k); /* written in reverse name order */
        write_file(n, NULL, bayer, sizeof bayer);
    }
    write_file(t_path("seq/.hidden"), NULL, "x", 1);
    struct cap_frame_seq *q;
    CHECK_EQ_INT(cap_frame_seq_open(dir, CAP_FRAMES_BAYER, &q), 0);
    CHECK_EQ_INT(cap_frame_seq_count(q), 3);
    CHECK(strstr(cap_frame_seq_name(q, 0), "f0.raw") != NULL);
    CHECK_EQ_INT(cap_frame_seq_load(q, 0, frame), 0);
    CHECK_EQ_INT(frame[0], 21); /* f0 was written last, with 10*2+1 */
    CHECK_EQ_INT(cap_frame_seq_load(q, 4, frame), 0);
    CHECK_EQ_INT(frame[0], 11); /* index 4 -> f1 */
    cap_frame_seq_close(q);

    write_file(t_path("list.txt"), "# frames\nseq/f2.raw\n\nseq/f0.raw\n", "", 0);
    CHECK_EQ_INT(cap_frame_seq_open(t_path("list.txt"), CAP_FRAMES_BAYER, &q), 0);
    CHECK_EQ_INT(cap_frame_seq_count(q), 2);
    CHECK_EQ_INT(cap_frame_seq_load(q, 0, frame), 0);
    CHECK_EQ_INT(frame[0], 1);
    cap_frame_seq_close(q);

    char comma[700];
    snprintf(comma, sizeof comma, "%s/f1.raw,%s/f2.raw", dir, dir);
    CHECK_EQ_INT(cap_frame_seq_open(comma, CAP_FRAMES_BAYER, &q), 0);
    CHECK_EQ_INT(cap_frame_seq_count(q), 2);
    cap_frame_seq_close(q);

    /* a fakenect recording: INDEX.txt lists d-, r- and a- files in order */
    char fk[300];
    snprintf(fk, sizeof fk, "%s/fake", t_dir);
    mkdir(fk, 0755);
    for (size_t i = 0; i < NPIX; i++) px[i] = 600;
    snprintf(cmd, sizeof cmd, "%s/d-1.000000-100.pgm", fk);
    write_file(cmd, "P5 640 480 65535\n", px, sizeof px);
    snprintf(cmd, sizeof cmd, "%s/r-1.010000-101.ppm", fk);
    write_file(cmd, "P6 640 480 255\n", rgb, sizeof rgb);
    snprintf(cmd, sizeof cmd, "%s/INDEX.txt", fk);
    write_file(cmd, "d-1.000000-100.pgm\na-1.005-100.dump\nr-1.010000-101.ppm\n", "", 0);
    CHECK_EQ_INT(cap_frame_seq_open(fk, CAP_FRAMES_DEPTH, &q), 0);
    CHECK_EQ_INT(cap_frame_seq_count(q), 1);
    CHECK_EQ_INT(cap_frame_seq_load(q, 0, frame), 0);
    cap_depth_unpack11(frame, px2);
    CHECK_EQ_INT(px2[1234], 600);
    cap_frame_seq_close(q);
    CHECK_EQ_INT(cap_frame_seq_open(fk, CAP_FRAMES_RGB, &q), 0);
    CHECK_EQ_INT(cap_frame_seq_count(q), 1);
    CHECK(strstr(cap_frame_seq_name(q, 0), "r-1.010000-101.ppm") != NULL);
    cap_frame_seq_close(q);
}

static void expect_load_error(const char *path, enum cap_frame_kind kind, const char *needle)
{
    struct cap_frame_seq *q;
    t_log[0] = 0;
    int rc = cap_frame_seq_open(path, kind, &q);
    if (rc == 0) {
        rc = cap_frame_seq_load(q, 0, frame);
        cap_frame_seq_close(q);
    }
    CHECK(rc < 0);
    CHECK(strstr(t_log, path) != NULL);
    CHECK(strstr(t_log, needle) != NULL);
    if (!strstr(t_log, needle)) NOTE("log: %s (wanted %s)", t_log, needle);
}

TEST(bad_frame_files_name_the_file_and_the_problem)
{
    write_file(t_path("small.raw"), NULL, bayer, 1000);
    expect_load_error(t_path("small.raw"), CAP_FRAMES_BAYER, "1000 bytes: not a raw 640x480 GRBG Bayer frame");
    expect_load_error(t_path("small.raw"), CAP_FRAMES_DEPTH, "1000 bytes: not a depth frame");
    write_file(t_path("qvga.pgm"), "P5 320 240 65535\n", px, 320 * 240 * 2);
    expect_load_error(t_path("qvga.pgm"), CAP_FRAMES_DEPTH, "PGM header says 320x240 maxval 65535, expected 640x480");
    for (size_t i = 0; i < NPIX; i++) px[i] = 100;
    px[640 * 3 + 5] = 4000;
    write_file(t_path("big.pgm"), "P5 640 480 65535\n", px, sizeof px);
    expect_load_error(t_path("big.pgm"), CAP_FRAMES_DEPTH, "pixel (5,3) value 4000 exceeds the 11-bit maximum 2047");
    write_file(t_path("short.pgm"), "P5 640 480 65535\n", px, 1000);
    expect_load_error(t_path("short.pgm"), CAP_FRAMES_DEPTH, "PGM raster is 1000 bytes, expected 614400");
    write_file(t_path("deep.ppm"), "P6 640 480 65535\n", rgb, sizeof rgb);
    expect_load_error(t_path("deep.ppm"), CAP_FRAMES_RGB, "PPM 640x480 maxval 65535");
    expect_load_error(t_path("missing.raw"), CAP_FRAMES_BAYER, "No such file or directory");
    char dir[300];
    snprintf(dir, sizeof dir, "%s/empty", t_dir);
    mkdir(dir, 0755);
    expect_load_error(dir, CAP_FRAMES_BAYER, "no frame files found");
}

int main(void)
{
    t_setup();
    RUN(pack11_matches_bitwise_reference_and_round_trips);
    RUN(rgb_to_bayer_keeps_each_sites_colour_grbg);
    RUN(fakenect_pgm_ppm_and_raw_files_load);
    RUN(sequences_lists_directories_and_fakenect_index);
    RUN(bad_frame_files_name_the_file_and_the_problem);
    t_teardown();
    return test_summary();
}
