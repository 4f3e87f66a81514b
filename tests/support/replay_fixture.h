/* SPDX-License-Identifier: Apache-2.0 */
/* replay_fixture.h — the capture-and-replay setup of the tests that run the whole appliance loop:
 * the test binary runs itself again over a capture the way `avatarbox run` does
 * (src/app/replay_exec.h: the replay shim preloaded, AVATARBOX_REPLAY = the capture), with
 * AVATARBOX_REPLAY_LIB the absolute path of build/libusb-replay.so ($RP_SHIM overrides).
 *
 *   int main(int argc, char **argv) {
 *       if (test_replay_setup(cap, "0.5", argv)) return 1;      (parent: only on failure)
 *       ... RUN(...) ...                                        (the replayed child)
 *   }
 *
 * speed: AVATARBOX_REPLAY_SPEED unless the environment sets one ("1" the recorded pace, "0.5"
 * half of it, "0" as fast as the loop takes packets). Returns 0 at once under the shim; in the
 * parent it execs, and returns 1 only after a "not ok - setup: ..." line naming what is missing.
 *
 * The driver tests replay a capture they synthesise first:
 *   struct cap_synth_report rep;
 *   test_replay_synth(path, &cfg, pattern, "0", &rep);   (written, checked, and AVATARBOX_REPLAY
 *                                                         = path at AVATARBOX_REPLAY_SPEED "0")
 * Its three steps (cap_pcap_create, cap_synth_run, cap_pcap_finish) are each a CHECK of the
 * calling case (test.h).
 *
 * Their files go to a scratch folder of the process, build/tests/NAME.PID (parallel runs apart):
 *   static struct test_scratch scr;  test_scratch_open(&scr, "kin-flt");
 *   cap = test_scratch_file(&scr, "in.pcap");      (up to TEST_SCRATCH_FILES paths)
 *   ... RUN ...; test_scratch_remove(&scr);        (the files named, then the folder)
 * Header only. */
#ifndef TESTS_REPLAY_FIXTURE_H
#define TESTS_REPLAY_FIXTURE_H
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include "app/replay_exec.h"
#include "capture/cap_pcap.h"
#include "capture/cap_synth.h"
#include <sys/stat.h>
#include <unistd.h>
#include "test.h"

static inline int test_replay_setup(const char *cap, const char *speed, char **argv)
{
    if (avb_replay_active()) return 0;
    char lib[PATH_MAX];
    const char *shim = getenv("RP_SHIM") ? getenv("RP_SHIM") : "build/libusb-replay.so";
    if (!realpath(shim, lib)) { printf("not ok - setup: %s missing\n", shim); return 1; }
    setenv("AVATARBOX_REPLAY_LIB", lib, 1);
    avb_replay_exec(cap, speed, argv);
    printf("not ok - setup: cannot run over the replay shim with %s\n", cap);
    return 1;
}

#define TEST_SCRATCH_FILES 4
struct test_scratch { char dir[128]; char path[TEST_SCRATCH_FILES][256]; int n; };

static inline void test_scratch_open(struct test_scratch *s, const char *name)
{
    s->n = 0;
    snprintf(s->dir, sizeof s->dir, "build/tests/%s.%d", name, (int)getpid());
    mkdir(s->dir, 0755);
}

static inline const char *test_scratch_file(struct test_scratch *s, const char *file)
{
    if (s->n >= TEST_SCRATCH_FILES) return NULL;
    char dir[sizeof s->dir];
    memcpy(dir, s->dir, sizeof dir); /* a copy: the paths live in the same struct */
    snprintf(s->path[s->n], sizeof s->path[s->n], "%s/%s", dir, file);
    return s->path[s->n++];
}

static inline void test_scratch_remove(const struct test_scratch *s)
{
    for (int i = 0; i < s->n; i++) remove(s->path[i]);
    rmdir(s->dir);
}

static inline void test_replay_synth(const char *path, const struct cap_synth_config *cfg, cap_frame_fn frames,
                                     const char *speed, struct cap_synth_report *rep)
{
    struct cap_writer *w;
    CHECK_EQ_INT(cap_pcap_create(path, 0, &w), 0);
    CHECK_EQ_INT(cap_synth_run(cfg, frames, NULL, w, NULL, NULL, rep), 0);
    CHECK_EQ_INT(cap_pcap_finish(w), 0);
    setenv("AVATARBOX_REPLAY", path, 1);
    setenv("AVATARBOX_REPLAY_SPEED", speed, 1);
}
#endif
