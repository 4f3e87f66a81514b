# SPDX-License-Identifier: Apache-2.0
# input: images, videos, folders and webcams through OpenCV (host-only; never in the Kinect loop).
MODULES += input
input_SRCS := src/host/input/input.cpp
input_DEPS := core
input_LDLIBS := $(shell pkg-config --libs opencv4 2>/dev/null)
src_host_input_CXXFLAGS += $(shell pkg-config --cflags opencv4 2>/dev/null)
