# SPDX-License-Identifier: Apache-2.0
# capture: the usbmon pcap reader/writer (docs/capture-format.md): what `avatarbox record` writes
# and the replay shim reads. The synthesiser of captures is host-only: src/host/capture (capsynth).
MODULES += capture
capture_SRCS := $(wildcard drivers/capture/*.c)
capture_DEPS := core
capture_LDLIBS :=
