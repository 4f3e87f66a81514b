/* SPDX-License-Identifier: Apache-2.0 */
/* pgm_patch IN OUT X0 Y0 X1 Y1 VALUE — copies a 16-bit PGM, setting a rectangle to VALUE (a test
 * occluder: a hand in front of the face in a depth map). */
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    if (argc != 8) { fprintf(stderr, "usage: pgm_patch IN OUT X0 Y0 X1 Y1 VALUE\n"); return 2; }
    FILE *f = fopen(argv[1], "rb");
    int w, h, max;
    if (!f || fscanf(f, "P5 %d %d %d", &w, &h, &max) != 3 || fgetc(f) == EOF) { fprintf(stderr, "pgm_patch: %s: bad PGM\n", argv[1]); return 1; }
    unsigned short *d = malloc((size_t)w * h * 2);
    if (!d || fread(d, 2, (size_t)w * h, f) != (size_t)w * h) { fprintf(stderr, "pgm_patch: %s: truncated\n", argv[1]); return 1; }
    fclose(f);
    int x0 = atoi(argv[3]), y0 = atoi(argv[4]), x1 = atoi(argv[5]), y1 = atoi(argv[6]), v = atoi(argv[7]);
    for (int y = y0 < 0 ? 0 : y0; y <= y1 && y < h; y++)
        for (int x = x0 < 0 ? 0 : x0; x <= x1 && x < w; x++) d[y * w + x] = (unsigned short)v;
    f = fopen(argv[2], "wb");
    if (!f) return 1;
    fprintf(f, "P5 %d %d %d\n", w, h, max);
    fwrite(d, 2, (size_t)w * h, f);
    return fclose(f) ? 1 : 0;
}
