# SPDX-License-Identifier: Apache-2.0
# track: multi-face tracking with stable ids, loss detection and one-euro landmark smoothing
# (src/track/track.h). No state outside struct trk, no allocation.
MODULES += track
track_SRCS := $(wildcard src/track/*.c)
track_DEPS := landmarks core
track_LDLIBS :=
