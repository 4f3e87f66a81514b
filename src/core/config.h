/* SPDX-License-Identifier: Apache-2.0 */
/* config.h — INI settings loaded through schema tables (one per module section).
 *
 * A module declares its keys in a static const table ending with {0}, with offsets into its own
 * settings struct (use the AVB_CFG_* macros: they check the field's C type at compile time):
 *
 *   struct kin_settings { int transfers; char serial[32]; };
 *   static const struct avb_cfg_key kin_keys[] = {
 *       AVB_CFG_INT(struct kin_settings, transfers, 1, 64, "16", "iso transfers in flight"),
 *       AVB_CFG_STRING(struct kin_settings, serial, "", "device serial, empty = first"),
 *       { 0 } };
 * and the application lists sections {name, keys, offset of the module struct in its settings
 * struct, help, optional cross-field validate hook} (see src/app/settings.c).
 *
 * File syntax: "[section]" lines, "key = value" lines, whole-line comments starting with '#' or ';',
 * blank lines, surrounding whitespace ignored. Unquoted values end at a '#' or ';' that follows
 * whitespace (an inline comment); "double quoted" strings keep everything, with \" and \\.
 * Values: int (decimal or 0x hex), double, bool (true/false, yes/no, on/off, 1/0), string (into a
 * fixed char array, too long is an error), enum (one of the listed names; the field gets the
 * name's value, its index unless a values table is given).
 * Every bad line is reported as "FILE:LINE: message" (unknown section or key, duplicate key, syntax,
 * bad or out-of-range value), loading goes on to find the rest, and the result is -EINVAL. A
 * re-opened section is allowed; a key given again is an error on each later line (even when its
 * first value was bad); keys under an unknown section are skipped (the header is the error).
 * Absent keys get their default, which is text parsed by the same code, so defaults are
 * range-checked too (avb_config_check_schema).
 * Limits: lines up to AVB_CFG_LINE_MAX bytes, files up to AVB_CFG_FILE_MAX bytes (a larger regular
 * file is refused with -EFBIG before reading; a device or pipe stops being read there, with an
 * error), a NUL byte is an error naming line and column, a directory gives -EISDIR, a UTF-8 byte
 * order mark at the start is skipped; up to AVB_CFG_MAX_KEYS keys over all sections (the
 * duplicate check keeps a fixed table of first lines on the stack). Loading uses stdio to read the file; nothing is kept
 * allocated after return, and values live in the caller's struct. Not thread-safe (init time). */
#ifndef AVB_CONFIG_H
#define AVB_CONFIG_H
#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#define AVB_CFG_LINE_MAX 1024
#define AVB_CFG_FILE_MAX (1 << 20) /* bytes read at most: a bigger file, or a device, is refused */
#define AVB_CFG_MAX_KEYS 512

enum avb_cfg_type { AVB_CFG_T_INT = 1, AVB_CFG_T_DOUBLE, AVB_CFG_T_BOOL, AVB_CFG_T_STRING, AVB_CFG_T_ENUM };

struct avb_cfg_key {
    const char *key;
    enum avb_cfg_type type;
    size_t offset;             /* into the section's struct */
    size_t size;               /* of the field: sizeof(int), sizeof(double), sizeof(bool), char array */
    double min, max;           /* int and double ranges (inclusive) */
    const char *const *names;  /* enum: NULL-terminated names */
    const int *values;         /* enum: value per name, or NULL for the index */
    const char *def;           /* default, as text in file syntax */
    const char *help;          /* one line, written above the key by avb_config_write */
};

struct avb_cfg_section {
    const char *name;
    const struct avb_cfg_key *keys; /* ends with an entry whose key is NULL */
    size_t offset;                  /* of the section's struct in the whole settings struct */
    const char *help;
    /* Optional cross-field check after loading; logs "FILE: [section] ..." and returns -EINVAL. */
    int (*validate)(const void *section_struct, const char *file);
};

/* The type checks are unevaluated comparisons: a field of the wrong type is a compile error. */
#define AVB_CFG__FIELD(st, f, ctype) offsetof(st, f), sizeof(((st *)0)->f) + 0 * sizeof(&((st *)0)->f == (ctype *)0)
#define AVB_CFG_INT(st, f, lo, hi, def, help) \
    { #f, AVB_CFG_T_INT, AVB_CFG__FIELD(st, f, int), (lo), (hi), NULL, NULL, (def), (help) }
#define AVB_CFG_DOUBLE(st, f, lo, hi, def, help) \
    { #f, AVB_CFG_T_DOUBLE, AVB_CFG__FIELD(st, f, double), (lo), (hi), NULL, NULL, (def), (help) }
#define AVB_CFG_BOOL(st, f, def, help) \
    { #f, AVB_CFG_T_BOOL, AVB_CFG__FIELD(st, f, bool), 0, 1, NULL, NULL, (def), (help) }
#define AVB_CFG_STRING(st, f, def, help) \
    { #f, AVB_CFG_T_STRING, offsetof(st, f), sizeof(((st *)0)->f) + 0 * sizeof(&((st *)0)->f[0] == (char *)0), \
      0, 0, NULL, NULL, (def), (help) }
#define AVB_CFG_ENUM(st, f, names, values, def, help) \
    { #f, AVB_CFG_T_ENUM, AVB_CFG__FIELD(st, f, int), 0, 0, (names), (values), (def), (help) }

/* Sets every key to its default. 0, or -EINVAL (logged) when a schema default is invalid. */
int avb_config_defaults(const struct avb_cfg_section *sections, size_t n, void *base);
/* Defaults, then the file. 0; -EINVAL after logging every bad line; -errno when unreadable. On
 * failure *base holds defaults merged with the good lines and should not be used. */
int avb_config_load(const char *path, const struct avb_cfg_section *sections, size_t n, void *base);
/* One override "section.key=value" (command line); `origin` names it in messages. The section's
 * validate hook runs after it; a rejected value leaves the field unchanged. */
int avb_config_set(const char *assignment, const char *origin, const struct avb_cfg_section *sections,
                   size_t n, void *base);
/* Writes a documented config file: a comment per section and per key (help, type, range or
 * names, default) above "key = value". base == NULL writes the defaults, else the current values. */
int avb_config_write(FILE *f, const struct avb_cfg_section *sections, size_t n, const void *base);
/* Checks a shipped, documented file against the schema without loading it: every schema key
 * appears exactly once with a comment line directly above it, and every key in the file is known.
 * 0, or -EINVAL after logging each problem. */
int avb_config_check_documented(const char *path, const struct avb_cfg_section *sections, size_t n);
/* Checks the tables themselves (types, sizes, ranges, enum names, defaults); 0 or -EINVAL. */
int avb_config_check_schema(const struct avb_cfg_section *sections, size_t n);
/* Enum helper: the name of `value` for an enum key, or "?". */
const char *avb_config_enum_name(const struct avb_cfg_key *k, int value);
#endif
