/* SPDX-License-Identifier: Apache-2.0 */
/* test_blend_sched.c — the weight schedule: parsing, file:line errors, integer interpolation. */
#include <errno.h>
#include "blend/blend_sched.h"
#include "blend_fixture.h"
#include "core/log.h"

static struct blend_sched s;

TEST(demo_parses)
{
    NEED_FIXTURE();
    CHECK_EQ_INT(blend_sched_parse(&s, blend_sched_demo, "demo", &fix_basis), 0);
    CHECK_EQ_INT(s.fps, 30);
    CHECK_EQ_INT(s.n_faces, 2);
    CHECK_EQ_INT(s.duration_ms, 9500);
    CHECK_EQ_INT(blend_sched_frames(&s), 286);
    CHECK(s.n_keys > 40);
}

TEST(interpolation)
{
    NEED_FIXTURE();
    const char *txt = "# test\nfps 10\n\nkey 1.0 AU12=1   # ramp from 0\nkey 2.0 AU12=0.5 face=1 AU26=-1\n"
                      "key 3.0 AU12=0\n";
    CHECK_EQ_INT(blend_sched_parse(&s, txt, "t.sched", &fix_basis), 0);
    CHECK_EQ_INT(s.n_faces, 2);         /* from the highest face used */
    CHECK_EQ_INT(s.duration_ms, 3000);  /* the last key */
    int au12 = blend_basis_find(&fix_basis, "AU12"), au26 = blend_basis_find(&fix_basis, "AU26");
    int16_t w[BLEND_MAX_TARGETS];
    blend_sched_sample(&s, 0, 0, fix_basis.n_targets, w);
    CHECK_EQ_INT(w[au12], 0);
    blend_sched_sample(&s, 500, 0, fix_basis.n_targets, w);
    CHECK_EQ_INT(w[au12], 16383);       /* half of 32767 */
    blend_sched_sample(&s, 1000, 0, fix_basis.n_targets, w);
    CHECK_EQ_INT(w[au12], 32767);
    blend_sched_sample(&s, 2000, 0, fix_basis.n_targets, w);
    CHECK_EQ_INT(w[au12], 16384);       /* 0.5 on face 0 (face=1 came after AU12=0.5) */
    blend_sched_sample(&s, 2500, 0, fix_basis.n_targets, w);
    CHECK_EQ_INT(w[au12], 8192);
    blend_sched_sample(&s, 9999, 0, fix_basis.n_targets, w);
    CHECK_EQ_INT(w[au12], 0);           /* holds the last value */
    blend_sched_sample(&s, 1000, 1, fix_basis.n_targets, w);
    CHECK_EQ_INT(w[au26], -16384);      /* face 1: 0 at t=0 .. -1 at 2 s */
    CHECK_EQ_INT(w[au12], 0);
    blend_sched_sample(&s, 2000, 1, fix_basis.n_targets, w);
    CHECK_EQ_INT(w[au26], -32768);
}

static void expect_err(const char *txt, const char *want)
{
    fix_log[0] = 0;
    avb_log_set_sink(fix_sink, NULL);
    int rc = blend_sched_parse(&s, txt, "bad.sched", &fix_basis);
    avb_log_set_sink(NULL, NULL);
    CHECK_EQ_INT(rc, -EINVAL);
    if (!strstr(fix_log, want)) { NOTE("log '%s' lacks '%s'", fix_log, want); CHECK(0); }
}

TEST(errors_name_file_and_line)
{
    NEED_FIXTURE();
    expect_err("fps 30\nkey 1 AU99=1\n", "bad.sched:2: unknown target 'AU99'");
    expect_err("fps 0\n", "bad.sched:1: fps 0");
    expect_err("fps 30 40\n", "bad.sched:1: 'fps' takes one value");
    expect_err("\n\nkey 1 AU12=2\n", "bad.sched:3: AU12=2: weight must be");
    expect_err("key 1 AU12=x\n", "weight must be");
    expect_err("key 2 AU12=1\nkey 1 AU12=0\n", "bad.sched:2: AU12 of face 0: key at 1.000 s is not after");
    expect_err("key -1 AU12=1\n", "bad.sched:1: key time '-1'");
    expect_err("key 1 face=4 AU12=1\n", "face '4'");
    expect_err("faces 1\nkey 1 face=1 AU12=1\n", "drives face 1 but 'faces' is 1");
    expect_err("jump 1\n", "bad.sched:1: unknown statement 'jump'");
    expect_err("key 1\n", "sets no target");
    expect_err("key 1 AU12\n", "expected NAME=WEIGHT");
    expect_err("# nothing\n", "nothing to play");
}

int main(void)
{
    RUN(demo_parses);
    RUN(interpolation);
    RUN(errors_name_file_and_line);
    return test_summary();
}
