/* board.h — linux-pc: names of the board's resources. Code refers to these names, never to numbers. */
#ifndef AVB_BOARD_H
#define AVB_BOARD_H
#define BOARD_NAME            "linux-pc"
#define BOARD_UART_PATH       "/dev/ttyUSB0"   /* display controller link (USB-serial adapter) */
#define BOARD_GPIO_CHIP_LABEL ""               /* no GPIO on a PC: the GPIO output needs a chip from config */
/* Output line names for a chip given in config (a USB GPIO adapter or gpio-sim with named lines). */
#define BOARD_GPIO_LINE_FACE      "avb-face"       /* high while a face is tracked */
#define BOARD_GPIO_LINE_STROBE    "avb-strobe"     /* one pulse per processed video frame */
#define BOARD_GPIO_LINE_HEARTBEAT "avb-heartbeat"  /* 1 Hz healthy, 5 Hz on a fault */
#endif
