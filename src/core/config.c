/* SPDX-License-Identifier: Apache-2.0 */
/* config.c — the schema-driven INI loader, writer and checkers of config.h. */
#include "core/config.h"
#include "core/log.h"
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#define MOD "config"

enum line_kind { L_BLANK, L_COMMENT, L_SECTION, L_KEY, L_ERROR };

struct line {
    enum line_kind kind;
    char *name;      /* section name or key */
    char *value;     /* unquoted value (L_KEY) */
    const char *err; /* L_ERROR */
};

static char *trim(char *s)
{
    while (isspace((unsigned char)*s)) s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1])) *--e = 0;
    return s;
}

static int valid_name(const char *s)
{
    if (!*s) return 0;
    for (; *s; s++)
        if (!isalnum((unsigned char)*s) && *s != '_' && *s != '-' && *s != '.') return 0;
    return 1;
}

/* Value text after '=': quoted string with \" \\ escapes, or raw text up to an inline comment. */
static const char *split_value(char *v, char **out)
{
    v = trim(v);
    if (*v == '"') {
        char *r = v + 1, *w = v;
        for (;; r++) {
            if (!*r) return "unterminated quoted string";
            if (*r == '"') break;
            if (*r == '\\') {
                if (r[1] != '"' && r[1] != '\\') return "bad escape in quoted string (only \\\" and \\\\)";
                r++;
            }
            *w++ = *r;
        }
        char *rest = trim(r + 1);
        *w = 0;
        if (*rest && *rest != '#' && *rest != ';') return "text after the closing quote";
        *out = v;
        return NULL;
    }
    for (char *p = v; *p; p++)
        if ((*p == '#' || *p == ';') && p > v && isspace((unsigned char)p[-1])) { *p = 0; break; }
    *out = trim(v);
    return NULL;
}

static void parse_line(char *s, struct line *l)
{
    memset(l, 0, sizeof *l);
    s = trim(s);
    if (!*s) { l->kind = L_BLANK; return; }
    if (*s == '#' || *s == ';') { l->kind = L_COMMENT; return; }
    l->kind = L_ERROR;
    if (*s == '[') {
        char *e = strchr(s, ']');
        if (!e) { l->err = "missing ']' in section header"; return; }
        char *rest = trim(e + 1);
        if (*rest && *rest != '#' && *rest != ';') { l->err = "text after section header"; return; }
        *e = 0;
        l->name = trim(s + 1);
        if (!valid_name(l->name)) { l->err = "bad section name"; return; }
        l->kind = L_SECTION;
        return;
    }
    char *eq = strchr(s, '=');
    if (!eq) { l->err = "expected 'key = value'"; return; }
    *eq = 0;
    l->name = trim(s);
    if (!valid_name(l->name)) { l->err = "bad or missing key name before '='"; return; }
    const char *e = split_value(eq + 1, &l->value);
    if (e) { l->err = e; return; }
    l->kind = L_KEY;
}

static const struct avb_cfg_section *find_section(const struct avb_cfg_section *s, size_t n, const char *name,
                                                 size_t *first_index)
{
    size_t idx = 0;
    for (size_t i = 0; i < n; i++) {
        if (!strcmp(s[i].name, name)) { *first_index = idx; return &s[i]; }
        for (const struct avb_cfg_key *k = s[i].keys; k->key; k++) idx++;
    }
    return NULL;
}

static const struct avb_cfg_key *find_key(const struct avb_cfg_section *s, const char *name, size_t *index)
{
    for (const struct avb_cfg_key *k = s->keys; k->key; k++)
        if (!strcmp(k->key, name)) { *index += (size_t)(k - s->keys); return k; }
    return NULL;
}

const char *avb_config_enum_name(const struct avb_cfg_key *k, int value)
{
    if (k->type != AVB_CFG_T_ENUM || !k->names) return "?";
    for (int i = 0; k->names[i]; i++)
        if ((k->values ? k->values[i] : i) == value) return k->names[i];
    return "?";
}

/* Parses text for key k into field; on error writes a message into err. */
static int parse_value(const struct avb_cfg_key *k, const char *t, void *field, char *err, size_t errlen)
{
    char *end;
    switch (k->type) {
    case AVB_CFG_T_INT: {
        const char *d = t + (*t == '-' || *t == '+');
        int hex = d[0] == '0' && (d[1] == 'x' || d[1] == 'X');
        errno = 0;
        long long v = strtoll(t, &end, hex ? 16 : 10);
        if (!*t || *end || errno) { snprintf(err, errlen, "'%s' is not an integer", t); return -EINVAL; }
        if ((double)v < k->min || (double)v > k->max) {
            snprintf(err, errlen, "%lld is out of range %.0f..%.0f", v, k->min, k->max);
            return -EINVAL;
        }
        *(int *)field = (int)v;
        return 0;
    }
    case AVB_CFG_T_DOUBLE: {
        errno = 0;
        double v = strtod(t, &end);
        if (!*t || *end || errno || !isfinite(v)) { snprintf(err, errlen, "'%s' is not a finite number", t); return -EINVAL; }
        if (v < k->min || v > k->max) {
            snprintf(err, errlen, "%g is out of range %g..%g", v, k->min, k->max);
            return -EINVAL;
        }
        *(double *)field = v;
        return 0;
    }
    case AVB_CFG_T_BOOL: {
        static const char *const yes[] = { "true", "yes", "on", "1" }, *const no[] = { "false", "no", "off", "0" };
        for (size_t i = 0; i < 4; i++) {
            if (!strcasecmp(t, yes[i])) { *(bool *)field = true; return 0; }
            if (!strcasecmp(t, no[i])) { *(bool *)field = false; return 0; }
        }
        snprintf(err, errlen, "'%s' is not a boolean (true/false, yes/no, on/off, 1/0)", t);
        return -EINVAL;
    }
    case AVB_CFG_T_STRING: {
        size_t len = strlen(t);
        if (len >= k->size) {
            snprintf(err, errlen, "string of %zu characters is longer than the limit of %zu", len, k->size - 1);
            return -EINVAL;
        }
        memcpy(field, t, len + 1);
        return 0;
    }
    case AVB_CFG_T_ENUM: {
        for (int i = 0; k->names && k->names[i]; i++)
            if (!strcmp(t, k->names[i])) { *(int *)field = k->values ? k->values[i] : i; return 0; }
        int n = snprintf(err, errlen, "'%s' is not one of", t);
        for (int i = 0; k->names && k->names[i] && n > 0 && (size_t)n < errlen; i++)
            n += snprintf(err + n, errlen - (size_t)n, "%s%s", i ? "|" : " ", k->names[i]);
        return -EINVAL;
    }
    }
    snprintf(err, errlen, "bad type %d in the schema", (int)k->type);
    return -EINVAL;
}

static size_t type_size(enum avb_cfg_type t)
{
    return t == AVB_CFG_T_INT || t == AVB_CFG_T_ENUM ? sizeof(int) : t == AVB_CFG_T_DOUBLE ? sizeof(double)
           : t == AVB_CFG_T_BOOL ? sizeof(bool) : 0;
}

int avb_config_check_schema(const struct avb_cfg_section *s, size_t n)
{
    int bad = 0;
    size_t total = 0;
    _Alignas(16) char tmp[AVB_CFG_LINE_MAX];
    char err[256];
    for (size_t i = 0; i < n; i++) {
        if (!s[i].name || !valid_name(s[i].name) || !s[i].keys) { LOG_E(MOD, "schema: section %zu has no valid name or keys", i); bad = 1; continue; }
        for (size_t j = 0; j < i; j++)
            if (s[j].name && !strcmp(s[j].name, s[i].name)) { LOG_E(MOD, "schema: section [%s] listed twice", s[i].name); bad = 1; }
        for (const struct avb_cfg_key *k = s[i].keys; k->key; k++, total++) {
            const char *why = NULL;
            if (!valid_name(k->key)) why = "bad key name";
            else if (!k->def || !k->help) why = "missing default or help";
            else if (k->type == AVB_CFG_T_STRING ? (k->size < 1 || k->size > sizeof tmp) : k->size != type_size(k->type)) why = "field size does not match its type";
            else if ((k->type == AVB_CFG_T_INT || k->type == AVB_CFG_T_DOUBLE) && !(k->min <= k->max)) why = "min > max";
            else if (k->type == AVB_CFG_T_INT && (k->min < INT_MIN || k->max > INT_MAX)) why = "int range exceeds int";
            else if (k->type == AVB_CFG_T_ENUM && (!k->names || !k->names[0])) why = "enum without names";
            for (const struct avb_cfg_key *o = s[i].keys; !why && o < k; o++)
                if (!strcmp(o->key, k->key)) why = "key listed twice";
            if (!why && parse_value(k, k->def, tmp, err, sizeof err)) why = err;
            if (why) { LOG_E(MOD, "schema: [%s] %s: %s", s[i].name, k->key ? k->key : "?", why); bad = 1; }
        }
    }
    if (total > AVB_CFG_MAX_KEYS) { LOG_E(MOD, "schema: %zu keys, more than AVB_CFG_MAX_KEYS %d", total, AVB_CFG_MAX_KEYS); bad = 1; }
    return bad ? -EINVAL : 0;
}

int avb_config_defaults(const struct avb_cfg_section *s, size_t n, void *base)
{
    char err[256];
    if (avb_config_check_schema(s, n)) return -EINVAL;
    for (size_t i = 0; i < n; i++)
        for (const struct avb_cfg_key *k = s[i].keys; k->key; k++)
            if (parse_value(k, k->def, (char *)base + s[i].offset + k->offset, err, sizeof err)) return -EINVAL;
    return 0;
}

/* Line reader with the file-size cap: every byte read counts towards AVB_CFG_FILE_MAX, so a
 * device or pipe without newlines (/dev/zero) ends after the cap instead of never. */
struct line_reader { FILE *f; size_t total; int lines; };
enum { RL_EOF, RL_LINE, RL_LONG, RL_NUL, RL_BIG };

/* Reads the next line into buf (NUL-terminated, newline removed). RL_LONG: over AVB_CFG_LINE_MAX
 * bytes (the rest of the line is skipped); RL_NUL: a NUL byte at column *col (1-based; the rest of
 * the line is skipped); RL_BIG: the file passed AVB_CFG_FILE_MAX bytes (stop reading; *col still
 * tells a NUL byte seen in that line). A UTF-8
 * byte order mark at the start of the file is skipped. */
static int read_line(struct line_reader *rd, char *buf, size_t size, size_t *col)
{
    size_t len = 0;
    int c, got = 0, kind = RL_LINE;
    *col = 0;
    while ((c = getc(rd->f)) != EOF) {
        got = 1;
        if (++rd->total > AVB_CFG_FILE_MAX) return RL_BIG;
        if (c == '\n') break;
        if (kind != RL_LINE) continue;
        if (c == 0) { kind = RL_NUL; *col = len + 1; continue; }
        if (len + 1 >= size) { kind = RL_LONG; continue; }
        buf[len++] = (char)c;
    }
    buf[len] = 0;
    if (!got) return RL_EOF;
    if (rd->lines++ == 0 && len >= 3 && !memcmp(buf, "\xEF\xBB\xBF", 3)) memmove(buf, buf + 3, len - 2);
    return kind;
}

/* Shared walk over a file for load (base != NULL) and for the documentation check (base == NULL). */
static int walk_file(const char *path, const struct avb_cfg_section *s, size_t n, void *base)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        int e = errno;
        LOG_E(MOD, "%s: cannot open: %s", path, strerror(e));
        return -e;
    }
    struct stat st;
    if (fstat(fileno(f), &st) == 0 && S_ISDIR(st.st_mode)) {
        LOG_E(MOD, "%s: is a directory, not a config file", path);
        fclose(f);
        return -EISDIR;
    }
    if (fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode) && st.st_size > AVB_CFG_FILE_MAX) {
        LOG_E(MOD, "%s: %lld bytes, larger than the limit of %d bytes for a config file", path,
              (long long)st.st_size, AVB_CFG_FILE_MAX);
        fclose(f);
        return -EFBIG;
    }
    struct line_reader rd = { f, 0, 0 };
    size_t col = 0;
    char buf[AVB_CFG_LINE_MAX + 1];
    errno = 0;
    uint32_t first_line[AVB_CFG_MAX_KEYS] = { 0 };
    const struct avb_cfg_section *cur = NULL;
    size_t cur_first = 0;
    int lineno = 0, errors = 0, skipping = 0, prev_comment = 0, r;
    char err[256];
    _Alignas(16) char tmp[AVB_CFG_LINE_MAX];
    while ((r = read_line(&rd, buf, sizeof buf, &col)) != RL_EOF) {
        lineno++;
        struct line l;
        if (r == RL_BIG) {
            if (col) LOG_E(MOD, "%s:%d: NUL byte at column %zu (not a text file?)", path, lineno, col);
            LOG_E(MOD, "%s:%d: stopped reading after %d bytes, the limit for a config file (not a text file?)",
                  path, lineno, AVB_CFG_FILE_MAX);
            errors++;
            break;
        }
        if (r == RL_NUL) { LOG_E(MOD, "%s:%d: NUL byte at column %zu (not a text file?)", path, lineno, col); errors++; prev_comment = 0; continue; }
        if (r == RL_LONG) { LOG_E(MOD, "%s:%d: line longer than %d bytes", path, lineno, AVB_CFG_LINE_MAX); errors++; prev_comment = 0; continue; }
        parse_line(buf, &l);
        int was_comment = prev_comment;
        prev_comment = l.kind == L_COMMENT;
        switch (l.kind) {
        case L_BLANK: case L_COMMENT:
            break;
        case L_ERROR:
            LOG_E(MOD, "%s:%d: %s", path, lineno, l.err);
            errors++;
            break;
        case L_SECTION:
            cur = find_section(s, n, l.name, &cur_first);
            skipping = !cur;
            if (!cur) { LOG_E(MOD, "%s:%d: unknown section [%s]", path, lineno, l.name); errors++; }
            break;
        case L_KEY: {
            if (!cur) {
                if (!skipping) { LOG_E(MOD, "%s:%d: key '%s' outside any [section]", path, lineno, l.name); errors++; }
                break;
            }
            size_t idx = cur_first;
            const struct avb_cfg_key *k = find_key(cur, l.name, &idx);
            if (!k) { LOG_E(MOD, "%s:%d: unknown key '%s' in [%s]", path, lineno, l.name, cur->name); errors++; break; }
            if (first_line[idx]) {
                LOG_E(MOD, "%s:%d: duplicate key [%s] %s (first set on line %u)", path, lineno, cur->name, k->key, first_line[idx]);
                errors++;
                break;
            }
            first_line[idx] = (uint32_t)lineno;
            if (!base) {
                if (!was_comment) { LOG_E(MOD, "%s:%d: [%s] %s has no comment line above it", path, lineno, cur->name, k->key); errors++; }
                if (parse_value(k, l.value, tmp, err, sizeof err)) { LOG_E(MOD, "%s:%d: [%s] %s = %s: %s", path, lineno, cur->name, k->key, l.value, err); errors++; }
            } else if (parse_value(k, l.value, (char *)base + cur->offset + k->offset, err, sizeof err)) {
                LOG_E(MOD, "%s:%d: [%s] %s = %s: %s", path, lineno, cur->name, k->key, l.value, err);
                errors++;
            }
            break;
        }
        }
    }
    int rerr = ferror(f) ? (errno ? errno : EIO) : 0;
    fclose(f);
    if (rerr) { LOG_E(MOD, "%s: read error: %s", path, strerror(rerr)); return -rerr; }
    if (!base) { /* documentation check: every schema key present */
        size_t idx = 0;
        for (size_t i = 0; i < n; i++)
            for (const struct avb_cfg_key *k = s[i].keys; k->key; k++, idx++)
                if (!first_line[idx]) { LOG_E(MOD, "%s: [%s] %s is not documented in this file", path, s[i].name, k->key); errors++; }
    } else if (!errors) {
        for (size_t i = 0; i < n; i++)
            if (s[i].validate && s[i].validate((char *)base + s[i].offset, path)) errors++;
    }
    return errors ? -EINVAL : 0;
}

int avb_config_load(const char *path, const struct avb_cfg_section *s, size_t n, void *base)
{
    int r = avb_config_defaults(s, n, base);
    return r ? r : walk_file(path, s, n, base);
}

int avb_config_check_documented(const char *path, const struct avb_cfg_section *s, size_t n)
{
    if (avb_config_check_schema(s, n)) return -EINVAL;
    return walk_file(path, s, n, NULL);
}

int avb_config_set(const char *assignment, const char *origin, const struct avb_cfg_section *s, size_t n, void *base)
{
    char line[AVB_CFG_LINE_MAX], err[256];
    if (!origin) origin = "override";
    if (strlen(assignment) >= sizeof line) { LOG_E(MOD, "%s: too long", origin); return -EINVAL; }
    strcpy(line, assignment);
    struct line l;
    parse_line(line, &l);
    char *dot = l.kind == L_KEY ? strchr(l.name, '.') : NULL;
    if (!dot) { LOG_E(MOD, "%s: '%s' is not section.key=value", origin, assignment); return -EINVAL; }
    *dot = 0;
    size_t idx = 0;
    const struct avb_cfg_section *sec = find_section(s, n, l.name, &idx);
    if (!sec) { LOG_E(MOD, "%s: unknown section [%s]", origin, l.name); return -EINVAL; }
    const struct avb_cfg_key *k = find_key(sec, dot + 1, &idx);
    if (!k) { LOG_E(MOD, "%s: unknown key '%s' in [%s]", origin, dot + 1, sec->name); return -EINVAL; }
    char *field = (char *)base + sec->offset + k->offset;
    _Alignas(16) char saved[AVB_CFG_LINE_MAX];
    if (k->size > sizeof saved) return -EINVAL;
    memcpy(saved, field, k->size);
    if (parse_value(k, l.value, field, err, sizeof err)) {
        LOG_E(MOD, "%s: [%s] %s = %s: %s", origin, sec->name, k->key, l.value, err);
        return -EINVAL;
    }
    if (sec->validate && sec->validate((char *)base + sec->offset, origin)) {
        memcpy(field, saved, k->size); /* a rejected override leaves the old value */
        return -EINVAL;
    }
    return 0;
}

static void write_string(FILE *f, const char *v)
{
    int quote = !*v || isspace((unsigned char)v[0]) || isspace((unsigned char)v[strlen(v) - 1]) || strpbrk(v, "#;\"\\");
    if (!quote) { fputs(v, f); return; }
    fputc('"', f);
    for (; *v; v++) {
        if (*v == '"' || *v == '\\') fputc('\\', f);
        fputc(*v, f);
    }
    fputc('"', f);
}

static void write_value(FILE *f, const struct avb_cfg_key *k, const void *field)
{
    switch (k->type) {
    case AVB_CFG_T_INT: fprintf(f, "%d", *(const int *)field); break;
    case AVB_CFG_T_DOUBLE: {
        double v = *(const double *)field;
        char b[64];
        snprintf(b, sizeof b, "%.15g", v);
        if (strtod(b, NULL) != v) snprintf(b, sizeof b, "%.17g", v);
        fputs(b, f);
        break;
    }
    case AVB_CFG_T_BOOL: fputs(*(const bool *)field ? "true" : "false", f); break;
    case AVB_CFG_T_STRING: write_string(f, field); break;
    case AVB_CFG_T_ENUM: fputs(avb_config_enum_name(k, *(const int *)field), f); break;
    }
}

static void write_kind(FILE *f, const struct avb_cfg_key *k)
{
    switch (k->type) {
    case AVB_CFG_T_INT: fprintf(f, "int %.0f..%.0f", k->min, k->max); break;
    case AVB_CFG_T_DOUBLE: fprintf(f, "number %g..%g", k->min, k->max); break;
    case AVB_CFG_T_BOOL: fputs("bool", f); break;
    case AVB_CFG_T_STRING: fprintf(f, "string, at most %zu characters", k->size - 1); break;
    case AVB_CFG_T_ENUM:
        for (int i = 0; k->names[i]; i++) fprintf(f, "%s%s", i ? "|" : "one of ", k->names[i]);
        break;
    }
}

int avb_config_write(FILE *f, const struct avb_cfg_section *s, size_t n, const void *base)
{
    _Alignas(16) char tmp[AVB_CFG_LINE_MAX];
    char err[256];
    if (avb_config_check_schema(s, n)) return -EINVAL;
    for (size_t i = 0; i < n; i++) {
        fprintf(f, "%s# %s\n[%s]\n", i ? "\n" : "", s[i].help ? s[i].help : s[i].name, s[i].name);
        for (const struct avb_cfg_key *k = s[i].keys; k->key; k++) {
            fprintf(f, "%s# %s (", k == s[i].keys ? "" : "\n", k->help);
            write_kind(f, k);
            fputs(", default ", f);
            parse_value(k, k->def, tmp, err, sizeof err);
            write_value(f, k, tmp);
            fprintf(f, ")\n%s = ", k->key);
            write_value(f, k, base ? (const char *)base + s[i].offset + k->offset : tmp);
            fputc('\n', f);
        }
    }
    return ferror(f) ? -EIO : 0;
}
