# SPDX-License-Identifier: Apache-2.0
# Board linux-pc: a Debian/x86-64 or arm64 host; used for development, CI and replay.
BOARD_NAME := linux-pc
