/* SPDX-License-Identifier: Apache-2.0 */
/* board.h — linux-pc: the host build on a PC (development, CI, replays). Code refers to these names, never to
 * numbers. The same values are the data files of board/host (gpio.conf, serial.conf), which the
 * outputs read at run time; tests/runtime/test_board_files.sh checks that both agree. */
#ifndef AVB_BOARD_H
#define AVB_BOARD_H
#define BOARD_NAME            "linux-pc"
#define BOARD_DATA_DIR        "board/host"         /* gpio.conf, serial.conf, NOTES.md */
#define BOARD_UART_PATH       "/dev/ttyUSB0"       /* display controller link (USB-serial adapter) */
#define BOARD_DISPLAY_PATH    "/dev/avatar-display" /* USB-CDC display controller (board/common/52-avatarbox-display.rules) */
#define BOARD_GPIO_CHIP_LABEL ""                   /* no GPIO on a PC: the GPIO output needs a chip from config */
/* Output line names for a chip given in config (a USB GPIO adapter or gpio-sim with named lines). */
#define BOARD_GPIO_LINE_FACE      "avb-face"       /* high while a face is tracked */
#define BOARD_GPIO_LINE_STROBE    "avb-strobe"     /* one pulse per processed video frame */
#define BOARD_GPIO_LINE_HEARTBEAT "avb-heartbeat"  /* 1 Hz healthy, 5 Hz on a fault */
#define BOARD_GPIO_LINE_FAULT     "avb-fault"      /* high while unhealthy */
#endif
