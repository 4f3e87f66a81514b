/* SPDX-License-Identifier: Apache-2.0 */
/* log.h — levelled logging for every module.
 *
 * LOG_E("kinect", "reply tag %u != %u", a, b);   -> "E kinect: reply tag 3 != 4\n" on the sink.
 * Levels: 0 error, 1 warn, 2 info, 3 debug, 4 trace. The threshold comes from config key
 * log.level or the AVATARBOX_LOG environment variable (a number or a name).
 * Safe in the real-time loop: a message is formatted into a 512-byte stack buffer (longer ones are
 * cut) and written with one write(2) to the sink; no heap, no stdio buffer. The sink can be replaced
 * (a test capturing messages, the appliance sending them to the journal). */
#ifndef AVB_LOG_H
#define AVB_LOG_H
#include <stdarg.h>

enum avb_log_level { AVB_LOG_ERROR, AVB_LOG_WARN, AVB_LOG_INFO, AVB_LOG_DEBUG, AVB_LOG_TRACE };

typedef void (*avb_log_sink_fn)(void *ctx, int level, const char *line, int len);

extern int avb_log_threshold;
void avb_log_set_level(int level);
/* Parses "error".."trace" or "0".."4"; returns the level or -EINVAL. */
int avb_log_parse_level(const char *s);
/* NULL restores the default sink (stderr). */
void avb_log_set_sink(avb_log_sink_fn fn, void *ctx);
void avb_log(int level, const char *module, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
void avb_vlog(int level, const char *module, const char *fmt, va_list ap);

#define AVB_LOG_AT(lvl, mod, ...) do { if ((lvl) <= avb_log_threshold) avb_log((lvl), (mod), __VA_ARGS__); } while (0)
#define LOG_E(mod, ...) AVB_LOG_AT(AVB_LOG_ERROR, mod, __VA_ARGS__)
#define LOG_W(mod, ...) AVB_LOG_AT(AVB_LOG_WARN, mod, __VA_ARGS__)
#define LOG_I(mod, ...) AVB_LOG_AT(AVB_LOG_INFO, mod, __VA_ARGS__)
#define LOG_D(mod, ...) AVB_LOG_AT(AVB_LOG_DEBUG, mod, __VA_ARGS__)
#define LOG_T(mod, ...) AVB_LOG_AT(AVB_LOG_TRACE, mod, __VA_ARGS__)
#endif
