# SPDX-License-Identifier: Apache-2.0
# app: build/avatarbox, one binary with subcommands (src/app/commands.def: each command is kiosk or
# host-only). The kiosk commands (run, record, config, version) live here; the host-only ones in
# src/host/cmd/ (module hostcmd, blendcmd), which a kiosk build (KIOSK := 1) leaves out.
# settings: the settings schema and loader and `avatarbox config` (tests check it on its own).
MODULES += settings
settings_SRCS := src/app/settings.c src/app/cmd_config.c
settings_DEPS := faces au blend out core
# app: the appliance loop and the replay re-exec (the part tests link).
MODULES += app
app_SRCS := src/app/appliance.c src/app/replay_exec.c src/app/csv_sink.c
app_DEPS := settings runner out preprocess faces blend kinect usb core
# appcmd: the kiosk commands but config.
MODULES += appcmd
appcmd_SRCS := src/app/cmd_run.c src/app/cmd_record.c src/app/cmd_version.c
appcmd_DEPS := app capture preview core
# `avatarbox version` names the OpenCV the host build decodes with (src/host/cvload) and the build's OPT.
ifneq ($(KIOSK),1)
appcmd_DEPS += cvload
endif
$(B)/obj/src/app/cmd_version.o: CPPFLAGS += -DAVB_BUILD_OPT='"$(strip $(OPT))"'

PROGS += avatarbox
avatarbox_SRCS := src/app/main.c
ifeq ($(KIOSK),1)
# `run --input` is host-only (src/host/cmd/run_input.c): the kiosk answers it with run_input_none.c.
avatarbox_SRCS += src/app/run_input_none.c
avatarbox_DEPS := appcmd settings
else
avatarbox_DEPS := appcmd settings hostcmd blendcmd
endif
