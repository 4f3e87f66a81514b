/* SPDX-License-Identifier: Apache-2.0 */
/* board.h — rpi5: Raspberry Pi 5, the kiosk for aarch64. Code refers to these names, never to
 * numbers. The same values are the data files of board/rpi5 (gpio.conf, serial.conf), which the
 * outputs read at run time; tests/runtime/test_board_files.sh checks that both agree. */
#ifndef AVB_BOARD_H
#define AVB_BOARD_H
#define BOARD_NAME            "rpi5"
#define BOARD_DATA_DIR        "board/rpi5"         /* gpio.conf, serial.conf, NOTES.md */
#define BOARD_UART_PATH       "/dev/ttyAMA0"
#define BOARD_DISPLAY_PATH    "/dev/avatar-display" /* USB-CDC display controller (board/common/52-avatarbox-display.rules) */
#define BOARD_GPIO_CHIP_LABEL "pinctrl-rp1"
#define BOARD_GPIO_LINE_FACE      "GPIO17"       /* face present */
#define BOARD_GPIO_LINE_STROBE    "GPIO27"       /* one pulse per processed frame */
#define BOARD_GPIO_LINE_HEARTBEAT "GPIO22"       /* toggles while healthy */
#define BOARD_GPIO_LINE_FAULT     "GPIO23"       /* high while unhealthy */
#endif
