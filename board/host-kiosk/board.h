/* SPDX-License-Identifier: Apache-2.0 */
/* board.h — host-kiosk: this PC built as the kiosk (board/host-kiosk/board.mk). Code refers to these
 * names, never to numbers. */
#ifndef AVB_BOARD_H
#define AVB_BOARD_H
#define BOARD_NAME            "host-kiosk"
#define BOARD_UART_PATH       "/dev/ttyUSB0"   /* display controller link (USB-serial adapter) */
#define BOARD_GPIO_CHIP_LABEL ""               /* no GPIO on a PC: the GPIO output needs a chip from config */
#endif
