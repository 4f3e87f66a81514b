/* SPDX-License-Identifier: Apache-2.0 */
/* rt.h — real-time mode for the loop (config key run.realtime).
 *
 * avb_rt_enter(prio) locks all current and future pages in RAM (mlockall, so no page fault can
 * stall a frame) and moves the calling thread to SCHED_FIFO at prio (1..99; threads it creates
 * later inherit it). Without the privilege (no CAP_SYS_NICE / CAP_IPC_LOCK, RLIMIT_MEMLOCK too
 * small) each refused step is logged once as a warning and the caller goes on: the result is then
 * -EPERM (or -ENOMEM from mlockall), never fatal by design. avb_rt_leave() undoes both. */
#ifndef AVB_RT_H
#define AVB_RT_H

#define AVB_RT_DEFAULT_PRIO 40 /* above normal tasks, below the kernel's threaded IRQ handlers (FIFO 50, USB among them) */

/* 0 when both steps succeeded, else the first step's -errno (already logged as a warning). */
int avb_rt_enter(int prio);
void avb_rt_leave(void);
#endif
