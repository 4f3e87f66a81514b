/* SPDX-License-Identifier: Apache-2.0 */
/* replay_exec.h — running a subcommand over a capture instead of a Kinect: the process re-executes
 * itself with LD_PRELOAD=libusb-replay.so and AVATARBOX_REPLAY=CAPTURE, so the very same driver
 * code that talks to a real Kinect through libusb-1.0 talks to the replay shim. The shim and an
 * empty capture (the default capture) are found by core/paths.h: AVATARBOX_REPLAY_LIB /
 * AVATARBOX_DATA_DIR, the install (PREFIX/lib/avatarbox, PREFIX/share/avatarbox), the binary's
 * own folder and the checkout's build. */
#ifndef AVB_REPLAY_EXEC_H
#define AVB_REPLAY_EXEC_H
/* Returns only on error (-errno, logged) or when already running under the shim (0). capture: the
 * file to replay ("" = the default capture, searched). speed is
 * the AVATARBOX_REPLAY_SPEED to use unless the caller's environment sets one ("1" recorded pace,
 * "0" as fast as the client takes packets). */
int avb_replay_exec(const char *capture, const char *speed, char **argv);
/* The command's start, CLOCK_MONOTONIC ns in decimal, set by `run` before the re-exec (kept if
 * already set), read by avb_app_open for the start-up line. */
#define AVB_T0_ENV "AVATARBOX_T0_NS"
/* 1 when this process runs under the replay shim. */
int avb_replay_active(void);
/* 1 when it runs under the shim "as fast as taken" (AVATARBOX_REPLAY_SPEED=0): the loop then paces
 * the replay by its own consumption (kin_set_backpressure), so every frame is processed. */
int avb_replay_unpaced(void);
#endif
