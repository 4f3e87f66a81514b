# SPDX-License-Identifier: Apache-2.0
# input: images, videos, folders and webcams through OpenCV (host-only; never in the Kinect loop).
MODULES += input
input_SRCS := src/host/input/input.cpp
input_DEPS := core
# Only the three OpenCV libraries it calls (Debian links without --as-needed: the whole
# pkg-config list would load about 240 libraries, GDAL and poppler among them, at every start).
input_LDLIBS := $(if $(shell pkg-config --exists opencv4 2>/dev/null && echo y),-lopencv_videoio -lopencv_imgcodecs -lopencv_imgproc -lopencv_core)
src_host_input_CXXFLAGS += $(shell pkg-config --cflags opencv4 2>/dev/null)
