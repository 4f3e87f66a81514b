/* board.h — rpi4/rpi5: names of the board's resources. Code refers to these names, never to numbers. */
#ifndef AVB_BOARD_H
#define AVB_BOARD_H
#define BOARD_NAME            "rpi4"
#define BOARD_UART_PATH       "/dev/serial0"   /* GPIO14/15 UART, enabled with enable_uart=1 */
#define BOARD_GPIO_CHIP_LABEL "pinctrl-bcm2711" /* Pi 5: "pinctrl-rp1"; found by label, not number */
/* Output lines by their names on the header chip (header pins 11, 13, 15). */
#define BOARD_GPIO_LINE_FACE      "GPIO17"   /* high while a face is tracked */
#define BOARD_GPIO_LINE_STROBE    "GPIO27"   /* one pulse per processed video frame */
#define BOARD_GPIO_LINE_HEARTBEAT "GPIO22"   /* 1 Hz healthy, 5 Hz on a fault */
#endif
