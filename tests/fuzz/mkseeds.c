/* SPDX-License-Identifier: Apache-2.0 */
/* mkseeds OUTDIR — writes the synthetic seeds of the model-loader fuzz targets (committed under
 * tests/fuzz/corpus/, regenerated with `make fuzz-seeds`): tiny landmark models through our own
 * blob writer (1 cascade x 1 depth-1 tree; 2 x 2 depth-2 trees with the float section) and tiny
 * blendshape bases (4 vertices, 2 targets, 2 triangles, 1 landmark). The detector seed is
 * tests/fuzz/corpus/det_model/tiny_haar.bin, from tests/fuzz/tiny_haar.xml via cascade_convert.
 * The display-protocol seeds are line captures from our encoder: a status frame, then faces frames
 * with 1 and 4 faces, all AUs and the ARKit weights, one of them with a flipped bit. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "blend/blend_basis.h"
#include "core/bytes.h"
#include "core/crc32.h"
#include "landmarks/landmarks.h"
#include "landmarks/lm_blob.h"
#include "out/proto_enc.h"

static float mean[2 * LM_POINTS], delta[2 * 64 * 2], thr[2 * 2 * 3], leaf[2 * 2 * 4 * 2 * LM_POINTS];
static uint32_t anchor[2 * 64], split[2 * 2 * 3 * 2];

static int lm_seed(const char *dir, const char *name, int cascades, int trees, int depth, int pool, int with_float)
{
    for (int i = 0; i < LM_POINTS; i++) {
        mean[2 * i] = 0.1f + 0.05f * (float)(i % 17);
        mean[2 * i + 1] = 0.2f + 0.2f * (float)(i / 17);
    }
    for (int k = 0; k < cascades * pool; k++) { anchor[k] = (uint32_t)(k * 7 % LM_POINTS); delta[2 * k] = 0.01f * (float)(k % 5); delta[2 * k + 1] = -0.02f; }
    int nodes = (1 << depth) - 1, leaves = 1 << depth;
    for (int i = 0; i < cascades * trees * nodes; i++) { split[2 * i] = (uint32_t)(i % pool); split[2 * i + 1] = (uint32_t)((i + 1) % pool); thr[i] = (float)(i * 3 - 4); }
    for (int i = 0; i < cascades * trees * leaves * 2 * LM_POINTS; i++) leaf[i] = 0.001f * (float)((i % 11) - 5);
    struct lm_blob_src s = { .points = LM_POINTS, .cascades = cascades, .trees = trees, .depth = depth, .pool = pool,
                             .mean = mean, .anchor = anchor, .delta = delta, .split_idx = split, .split_thr = thr, .leaf = leaf };
    char path[512];
    snprintf(path, sizeof path, "%s/lm_model/%s", dir, name);
    return lm_blob_write(path, &s, with_float, NULL);
}

static int blend_seed(const char *dir, const char *name, int nlm)
{
    const int nv = 4, nt = 2, ntri = 2;
    size_t n = blend_blob_size(nv, nt, ntri, nlm);
    uint8_t *b = calloc(1, n), *p = b + BLEND_HEADER_SIZE;
    avb_put_le32(b, BLEND_MAGIC);
    avb_put_le16(b + 4, 1);
    avb_put_le16(b + 6, BLEND_HEADER_SIZE);
    avb_put_le16(b + 8, nv);
    avb_put_le16(b + 10, nt);
    avb_put_le16(b + 12, ntri);
    b[14] = BLEND_DELTA_FRAC_BITS;
    b[15] = BLEND_UNIT_MM;
    avb_put_le32(b + 16, (uint32_t)(n - BLEND_HEADER_SIZE));
    avb_put_le16(b + 24, (uint16_t)nlm);
    strcpy((char *)p, "AU12"); strcpy((char *)p + 32, "jawOpen"); p += 32 * nt;
    p[0] = 0; p[2] = 12; p[4] = 1; p[5] = 0; p += 4 * nt;
    for (int v = 0; v < nv * 3; v++, p += 4) avb_put_le32(p, (uint32_t)(v * 1024 - 3000));
    static const uint16_t tri[6] = { 0, 1, 2, 0, 2, 3 };
    for (int i = 0; i < 3 * ntri; i++, p += 2) avb_put_le16(p, tri[i]);
    for (int i = 0; i < nlm; i++, p += 2) avb_put_le16(p, (uint16_t)(i % nv));
    for (int i = 0; i < nt * nv * 3; i++, p += 2) avb_put_le16(p, (uint16_t)(i * 17 - 100));
    avb_put_le32(b + 20, avb_crc32(0, b + BLEND_HEADER_SIZE, n - BLEND_HEADER_SIZE));
    struct blend_basis bb;
    int r = blend_basis_parse(b, n, name, &bb); /* the seed is a valid basis */
    char path[512];
    snprintf(path, sizeof path, "%s/blend_basis/%s", dir, name);
    FILE *f = r ? NULL : fopen(path, "wb");
    if (!r) r = f && fwrite(b, 1, n, f) == n ? 0 : -1;
    if (f) fclose(f);
    free(b);
    return r;
}

static int proto_seed(const char *dir, const char *name, int n_faces, int n_arkit, int flip)
{
    static struct proto_enc e;
    static struct proto_enc_face f[PROTO_MAX_FACES];
    static uint8_t line[4 * PROTO_MAX_WIRE];
    if (proto_enc_init(&e, PROTO_MAX_AU, n_arkit)) return -1;
    struct proto_status st = { .fps_c = 3000, .frames = 90, .sensor = PROTO_SENSOR_STREAMING, .uptime_s = 3 };
    size_t n = proto_enc_status(&e, 1000, &st, line);
    for (int i = 0; i < n_faces; i++) {
        f[i] = (struct proto_enc_face){ .id = (uint16_t)(i + 1), .flags = PROTO_F_DEPTH, .yaw_cdeg = -625,
                                        .t_mm = { 10, -20, 900 } };
        for (int k = 0; k < PROTO_MAX_AU; k++) f[i].au_q15[k] = (int16_t)(k * 1000);
        for (int k = 0; k < PROTO_ARKIT_N; k++) f[i].arkit_q15[k] = (int16_t)(k * 600);
    }
    n += proto_enc_faces(&e, 34333, f, n_faces, line + n);
    n += proto_enc_faces(&e, 67666, f, n_faces, line + n);
    if (flip) line[n / 2] ^= 0x10;
    char path[512];
    snprintf(path, sizeof path, "%s/proto_dec/%s.bin", dir, name);
    FILE *o = fopen(path, "wb");
    if (!o || fwrite(line, 1, n, o) != n) { fprintf(stderr, "mkseeds: %s: cannot write\n", path); if (o) fclose(o); return -1; }
    return fclose(o) ? -1 : 0;
}

int main(int argc, char **argv)
{
    if (argc != 2) { fprintf(stderr, "usage: mkseeds OUTDIR\n"); return 2; }
    int r = lm_seed(argv[1], "one_tree", 1, 1, 1, 2, 0);
    if (!r) r = lm_seed(argv[1], "two_cascades_float", 2, 2, 2, 8, 1);
    if (!r) r = blend_seed(argv[1], "four_vertices", 1);
    if (!r) r = blend_seed(argv[1], "no_landmarks", 0);
    if (!r) r = proto_seed(argv[1], "one_face", 1, 0, 0);
    if (!r) r = proto_seed(argv[1], "four_faces_arkit", 4, PROTO_ARKIT_N, 0);
    if (!r) r = proto_seed(argv[1], "four_faces_bitflip", 4, PROTO_ARKIT_N, 1);
    if (r) fprintf(stderr, "mkseeds: failed (%d)\n", r);
    return r ? 1 : 0;
}
