/* SPDX-License-Identifier: Apache-2.0 */
/* board.h — host-kiosk: this PC built as the kiosk (board/host-kiosk/board.mk). Code refers to these names, never to
 * numbers. The same values are the data files of board/host (gpio.conf, serial.conf), which the
 * outputs read at run time; tests/runtime/test_board_files.sh checks that both agree. */
#ifndef AVB_BOARD_H
#define AVB_BOARD_H
#define BOARD_NAME            "host-kiosk"
#define BOARD_DATA_DIR        "board/host"         /* gpio.conf, serial.conf, NOTES.md */
#define BOARD_UART_PATH       "/dev/ttyUSB0"
#define BOARD_DISPLAY_PATH    "/dev/avatar-display" /* USB-CDC display controller (board/common/52-avatarbox-display.rules) */
#define BOARD_GPIO_CHIP_LABEL ""
#define BOARD_GPIO_LINE_FACE      "avb-face"       /* face present */
#define BOARD_GPIO_LINE_STROBE    "avb-strobe"     /* one pulse per processed frame */
#define BOARD_GPIO_LINE_HEARTBEAT "avb-heartbeat"  /* toggles while healthy */
#define BOARD_GPIO_LINE_FAULT     "avb-fault"      /* high while unhealthy */
#endif
