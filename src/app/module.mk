# app: build/avatarbox, one binary with subcommands (src/app/commands.def). Modules that provide
# a subcommand add themselves with `avatarbox_MODS += name` in their own module.mk.
# Module `app` is the part tests link too: the appliance loop, settings and the replay re-exec.
MODULES += app
app_SRCS := src/app/appliance.c src/app/replay_exec.c src/app/settings.c src/app/run_input.c src/app/csv_sink.c
# Everything a program or test that links `app` needs, in one list.
APP_MODS := app runner blend faces track detect landmarks pose posecanon preprocess preview input kinect usb core
PROGS += avatarbox
avatarbox_SRCS := $(filter-out $(app_SRCS),$(wildcard src/app/*.c))
avatarbox_MODS += app runner core
avatarbox_MODS += capture
avatarbox_MODS += detect landmarks pose posecanon

# `make run`, after the loop: the avatar preview video (a scripted weight schedule until
# the AU engine drives it) — build/demo.avi and PNG frames in build/demo_png/.
.PHONY: run-demo
run-demo:
	$(B)/avatarbox preview --demo --out $(B)/demo.avi
RUN_AFTER += run-demo
avatarbox_MODS += preview
avatarbox_MODS += blend
