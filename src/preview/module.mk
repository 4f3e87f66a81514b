# SPDX-License-Identifier: Apache-2.0
# preview: software rasteriser (z-buffer, flat/Gouraud), framebuffer backend, the face overlay and
# PNG writing (pv_png.c) and PPM reading, all plain C, outside the real-time loop. The video writer
# (OpenCV) is host-only: src/host/preview (pvvideo).
MODULES += preview
preview_SRCS := $(wildcard src/preview/*.c)
preview_DEPS := pose core
preview_LDLIBS :=
