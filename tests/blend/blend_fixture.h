/* SPDX-License-Identifier: Apache-2.0 */
/* blend_fixture.h — shared set-up of the blend tests: the decoded npm mesh and a generated basis.
 * Both come from build/npm (made by src/tools/ensure-npm.sh, an EXTRA_TEST input); a test SKIPs
 * when it is absent. The basis is generated once per binary (about 0.5 s). */
#ifndef AVB_BLEND_FIXTURE_H
#define AVB_BLEND_FIXTURE_H
#include <stdlib.h>
#include "basisgen/bg_gen.h"
#include "basisgen/bg_mesh.h"
#include "blend/blend_basis.h"
#include "support/test.h"

#define FIX_NPM "build/npm/node_modules"

static struct bg_mesh fix_mesh;
static struct bg_result *fix_res;
static void *fix_blob;
static size_t fix_len;
static struct blend_basis fix_basis;
static int fix_state;   /* 0 not tried, 1 ready, -1 npm inputs absent, -2 generation failed */

static inline int fix_load(void)
{
    if (fix_state) return fix_state;
    fix_state = -1;
    FILE *f = fopen(FIX_NPM "/@mediapipe/face_mesh/face_mesh.js", "r");
    if (!f) return fix_state;
    fclose(f);
    fix_state = -2;
    fix_res = calloc(1, sizeof *fix_res);
    if (!fix_res || bg_mesh_load_npm(FIX_NPM, &fix_mesh) || bg_generate(&fix_mesh, fix_res) ||
        bg_blob_build(&fix_mesh, fix_res, &fix_blob, &fix_len) ||
        blend_basis_parse(fix_blob, fix_len, "fixture", &fix_basis))
        return fix_state;
    return fix_state = 1;
}
/* Absent npm inputs skip; a decode or generation error fails the case. */
#define NEED_FIXTURE() do { int st_ = fix_load(); if (st_ == -1) SKIP("build/npm absent (run src/tools/ensure-npm.sh)"); \
    if (st_ != 1) { CHECK(!"mesh decode or basis generation failed"); return; } } while (0)

/* Log capture: the last error line. */
static char fix_log[512];
static inline void fix_sink(void *ctx, int level, const char *line, int len)
{
    (void)ctx; (void)level;
    snprintf(fix_log, sizeof fix_log, "%.*s", len, line);
}
#endif
