/* SPDX-License-Identifier: Apache-2.0 */
/* test.h — the unit-test contract: one binary per subject, one line per case.
 *
 *   TEST(name) { CHECK(x == 1); CHECK_EQ_INT(a, b); CHECK_NEAR(x, y, eps); if (!data) SKIP("why"); }
 *   int main(void) { RUN(name); ...; return test_summary(); }
 *
 * Each RUN prints "ok - name", "not ok - name" (after the failing checks, with file:line) or
 * "skip - name: reason". tests/run.sh counts those lines across all binaries and scripts, so a
 * binary that crashes or exits non-zero without a "not ok" line still counts as one failure. */
#ifndef AVB_TEST_H
#define AVB_TEST_H
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <setjmp.h>

static int t_case_failed, t_passed, t_failed, t_skipped;
static const char *t_skip_reason;
static jmp_buf t_skip_jmp;

#define TEST(name) static void name(void)
#define CHECK(c) do { if (!(c)) { t_case_failed = 1; \
    fprintf(stdout, "#   %s:%d: CHECK(%s) failed\n", __FILE__, __LINE__, #c); } } while (0)
#define CHECK_EQ_INT(a, b) do { long long t_a = (long long)(a), t_b = (long long)(b); if (t_a != t_b) { \
    t_case_failed = 1; fprintf(stdout, "#   %s:%d: %s == %s failed: %lld != %lld\n", \
    __FILE__, __LINE__, #a, #b, t_a, t_b); } } while (0)
#define CHECK_NEAR(a, b, eps) do { double t_a = (double)(a), t_b = (double)(b); \
    if (!(fabs(t_a - t_b) <= (eps))) { t_case_failed = 1; fprintf(stdout, \
    "#   %s:%d: |%s - %s| <= %g failed: %.9g vs %.9g\n", __FILE__, __LINE__, #a, #b, \
    (double)(eps), t_a, t_b); } } while (0)
/* Stops the current case, counted as skipped (use when optional real data or a peer is absent). */
#define SKIP(reason) do { t_skip_reason = (reason); longjmp(t_skip_jmp, 1); } while (0)
/* Prints a diagnostic line that the runner ignores. */
#define NOTE(...) do { fputs("# ", stdout); fprintf(stdout, __VA_ARGS__); fputc('\n', stdout); } while (0)

static inline void t_run(const char *name, void (*fn)(void))
{
    t_case_failed = 0;
    t_skip_reason = NULL;
    if (setjmp(t_skip_jmp) == 0)
        fn();
    if (t_skip_reason) {
        printf("skip - %s: %s\n", name, t_skip_reason);
        t_skipped++;
    } else if (t_case_failed) {
        printf("not ok - %s\n", name);
        t_failed++;
    } else {
        printf("ok - %s\n", name);
        t_passed++;
    }
    fflush(stdout);
}
#define RUN(name) t_run(#name, name)

static inline int test_summary(void)
{
    printf("# %d passed, %d failed, %d skipped\n", t_passed, t_failed, t_skipped);
    return t_failed ? 1 : 0;
}

/* Path of the shared real data ($AVATARBOX_SHARED_DATA, else ../shared/data from the project
 * root), or NULL when it is absent (no README.md there): the tests that need it then skip. A
 * variable naming a folder without the data says so once on stderr. */
static inline const char *test_shared_data(void)
{
    const char *p = getenv("AVATARBOX_SHARED_DATA");
    static char buf[4096];
    static int told;
    snprintf(buf, sizeof buf, "%s", p && *p ? p : "../shared/data");
    char readme[4200];
    snprintf(readme, sizeof readme, "%s/README.md", buf);
    FILE *f = fopen(readme, "r");
    if (!f) {
        if (p && *p && !told++)
            fprintf(stderr, "# AVATARBOX_SHARED_DATA=%s: no README.md there, the shared data is taken as absent\n", p);
        return NULL;
    }
    fclose(f);
    return buf;
}
#endif
