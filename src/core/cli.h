/* SPDX-License-Identifier: Apache-2.0 */
/* cli.h — table-driven long options for the commands that take only `--name [value]` options.
 *
 *   struct o { const char *out; int frames; struct avb_cli_size size; int dump; };
 *   static const struct avb_cli_opt tab[] = {
 *       AVB_CLI_STR(struct o, out, "--out"),
 *       AVB_CLI_INT(struct o, frames, "--frames", 1, 1000000),
 *       AVB_CLI_SIZE(struct o, size, "--size", 32, 1024),
 *       AVB_CLI_SET(struct o, dump, "--dump", 1),
 *       { 0 } };
 *   if (avb_cli_parse("display", tab, &opts, argc, argv)) return usage(stderr);
 *
 * Every argument after argv[0] must be an option of the table. Values are checked whole: an INT
 * is a decimal integer in [min, max] ("12x" and "" are errors), a FLOAT a finite number in
 * [min, max], a SIZE is WxH with both sides in [min, max]. The first bad argument gets one line on
 * stderr naming the command, the option and the value, with what was expected:
 *   avatarbox display: --frames 'abc': expected a whole number from 1 to 1000000
 * and -EINVAL is returned; options already parsed keep their values, the rest keep the defaults
 * the caller put in the struct. No allocation, no global state; any thread. */
#ifndef AVB_CLI_H
#define AVB_CLI_H
#include <stddef.h>

enum avb_cli_kind { AVB_CLI_K_SET, AVB_CLI_K_STR, AVB_CLI_K_INT, AVB_CLI_K_FLOAT, AVB_CLI_K_SIZE };

struct avb_cli_size { int w, h; };

struct avb_cli_opt {
    const char *name;          /* "--frames"; NULL ends the table */
    enum avb_cli_kind kind;
    size_t off;                /* of the field in the caller's struct */
    double min, max;           /* INT, FLOAT, SIZE: the accepted range; SET: min is the value stored */
};

#define AVB_CLI_SET(T, f, n, v) { n, AVB_CLI_K_SET, offsetof(T, f), v, v }              /* int f = v */
#define AVB_CLI_STR(T, f, n) { n, AVB_CLI_K_STR, offsetof(T, f), 0, 0 }                  /* const char *f */
#define AVB_CLI_INT(T, f, n, lo, hi) { n, AVB_CLI_K_INT, offsetof(T, f), lo, hi }        /* int f */
#define AVB_CLI_FLOAT(T, f, n, lo, hi) { n, AVB_CLI_K_FLOAT, offsetof(T, f), lo, hi }    /* float f */
#define AVB_CLI_SIZE(T, f, n, lo, hi) { n, AVB_CLI_K_SIZE, offsetof(T, f), lo, hi }      /* struct avb_cli_size f */

/* Parses argv[1..argc) into dst. 0, or -EINVAL after the message above. */
int avb_cli_parse(const char *cmd, const struct avb_cli_opt *tab, void *dst, int argc, char **argv);
#endif
