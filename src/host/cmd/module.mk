# SPDX-License-Identifier: Apache-2.0
# The host-only commands of build/avatarbox (src/app/commands.def, scope HOST): not in a kiosk build.
# hostcmd: dump, synth, faces and `run --input` (OpenCV decoding through src/host/input, loaded
# at the first use: src/host/cvload).
MODULES += hostcmd
hostcmd_SRCS := src/host/cmd/cmd_dump.c src/host/cmd/cmd_synth.c src/host/cmd/cmd_faces.c src/host/cmd/run_input.c src/host/cmd/cmd_display.c
hostcmd_DEPS := app runner out blend cvload capsynth preview detect landmarks pose posecanon preprocess faces core
# blendcmd: basis and preview, also linked alone into build/blendtool (src/host/basisgen/module.mk).
MODULES += blendcmd
blendcmd_SRCS := src/host/cmd/cmd_basis.c src/host/cmd/cmd_preview.c
blendcmd_DEPS := basisgen blend preview cvload core

# `make run`, after the loop: the avatar preview video (a scripted weight schedule until the AU
# engine drives it) — build/demo.avi and PNG frames in build/demo_png/.
.PHONY: run-demo
run-demo:
	$(B)/avatarbox preview --demo --out $(B)/demo.avi
RUN_AFTER += run-demo
