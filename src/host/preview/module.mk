# SPDX-License-Identifier: Apache-2.0
# pvvideo: MJPG/AVI video of the preview through OpenCV (pv_video.h), behind `avatarbox preview`.
# Host-only; the rest of the preview (rasteriser, framebuffer, overlay, PNG) is src/preview.
MODULES += pvvideo
pvvideo_SRCS := src/host/preview/pv_video.cpp
pvvideo_DEPS := preview core
src_host_preview_CXXFLAGS += $(shell pkg-config --cflags opencv4 2>/dev/null)
pvvideo_LDLIBS := -lopencv_videoio -lopencv_imgproc -lopencv_core
