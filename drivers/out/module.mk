# SPDX-License-Identifier: Apache-2.0
# outdrv: the output devices: the serial line (termios), UDP senders and the GPIO HAL (gpio.c) with
# the libgpiod backend it includes chosen from `pkg-config --modversion libgpiod` (AVB_GPIOD_MAJOR:
# 1.x gpio_gpiod1.c, 2.x gpio_gpiod2.c, absent gpio_none.c) plus the in-memory fake. The backend
# files are not compiled on their own; tests/out/test_gpio_backends.sh compiles gpio.c with each.
MODULES += outdrv
GPIOD_VERSION := $(shell $(PKG_CONFIG) --modversion libgpiod 2>/dev/null)
GPIOD_MAJOR := $(firstword $(subst ., ,$(GPIOD_VERSION)))
ifneq ($(GPIOD_MAJOR),)
drivers_out_CFLAGS += -DAVB_GPIOD_MAJOR=$(GPIOD_MAJOR)
outdrv_LDLIBS := $(shell $(PKG_CONFIG) --libs libgpiod)
endif
outdrv_DEPS := core
outdrv_SRCS := drivers/out/serial.c drivers/out/udp.c drivers/out/gpio.c
