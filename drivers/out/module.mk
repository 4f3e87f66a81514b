# SPDX-License-Identifier: Apache-2.0
# outdrv: the output devices: the serial line (termios), UDP senders and the GPIO HAL with its
# libgpiod backend chosen from `pkg-config --modversion libgpiod` (1.x: gpio_gpiod1.c, 2.x:
# gpio_gpiod2.c, absent: gpio_none.c) plus the in-memory fake.
MODULES += outdrv
GPIOD_VERSION := $(shell $(PKG_CONFIG) --modversion libgpiod 2>/dev/null)
GPIOD_MAJOR := $(firstword $(subst ., ,$(GPIOD_VERSION)))
ifeq ($(GPIOD_MAJOR),)
outdrv_GPIO := drivers/out/gpio_none.c
else ifeq ($(GPIOD_MAJOR),1)
outdrv_GPIO := drivers/out/gpio_gpiod1.c
outdrv_LDLIBS := $(shell $(PKG_CONFIG) --libs libgpiod)
else
outdrv_GPIO := drivers/out/gpio_gpiod2.c
outdrv_LDLIBS := $(shell $(PKG_CONFIG) --libs libgpiod)
endif
outdrv_DEPS := core
outdrv_SRCS := drivers/out/serial.c drivers/out/udp.c drivers/out/gpio.c $(outdrv_GPIO)
