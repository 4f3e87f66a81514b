/* SPDX-License-Identifier: Apache-2.0 */
/* settings.h — every runtime setting of avatarbox, one section struct per module (settings.def).
 *
 *   struct avb_settings s;
 *   if (avb_settings_load(&s, avb_settings_default_path())) return 1;   // every bad line logged
 *   avb_settings_apply_log(&s);
 *   ... s.kinect.transfers, s.run.max_frames ...
 *
 * The file is config/avatarbox.conf (INI, see core/config.h for the syntax and the rules); an
 * absent key takes its documented default. Strings live in fixed arrays (limits below), so the
 * struct can be copied and nothing is allocated. To add a section see src/app/settings.def. */
#ifndef AVB_SETTINGS_H
#define AVB_SETTINGS_H
#include <stdbool.h>
#include "core/config.h"
#include "au/au.h"
#include "core/watchdog.h"
#include "blend/blend_cfg.h"
#include "faces/faces.h"
#include "out/out_cfg.h"

/* [log] */
struct avb_log_settings {
    int level; /* enum avb_log_level (core/log.h): error, warn, info, debug, trace */
};

/* [kinect] */
enum avb_depth_format { AVB_DEPTH_11BIT, AVB_DEPTH_10BIT };
enum avb_video_format { AVB_VIDEO_BAYER, AVB_VIDEO_IR };
enum avb_damaged_frames { AVB_DAMAGED_DROP, AVB_DAMAGED_MARK };
/* LED: the value is the code of the motor device's SET_LED request (reference kinect-v1-protocol.md,
 * "LED codes": 0 off, 1 green, 2 red, 3 yellow, 4 blink green, 6 blink red/yellow); -1 = leave it. */
#define AVB_LED_KEEP (-1)
#define AVB_KINECT_SERIAL_MAX 32
struct avb_kinect_settings {
    char serial[AVB_KINECT_SERIAL_MAX]; /* empty = the index-th device found */
    int index;
    int depth_format;         /* enum avb_depth_format */
    int video_format;         /* enum avb_video_format */
    int transfers;            /* iso transfers in flight per stream */
    int packets_per_transfer; /* iso packets per transfer (multiple of 8) */
    int frame_slots;          /* frame buffers per stream */
    int damaged_frames;       /* enum avb_damaged_frames */
    int led;                  /* SET_LED code or AVB_LED_KEEP */
    int reconnect_timeout_s;  /* after the Kinect left: reopen it for this long, then give up (exit 3); 0 = give up at once */
};

/* [run] */
#define AVB_RUN_PATH_MAX 256
enum avb_run_source { AVB_SOURCE_REPLAY, AVB_SOURCE_KINECT };
struct avb_run_settings {
    int source;                     /* enum avb_run_source */
    char capture[AVB_RUN_PATH_MAX]; /* usbmon pcap replayed when no Kinect is used */
    int stats_interval_ms;          /* 0 = no periodic statistics */
    int max_frames;                 /* 0 = until the end of input or a signal */
    int idle_timeout_ms;            /* end the loop after this long without a frame; 0 = never */
    bool realtime;                  /* SCHED_FIFO + mlockall when permitted (core/rt.h) */
};

extern const struct avb_cfg_key avb_log_cfg_keys[];
extern const struct avb_cfg_key avb_kinect_cfg_keys[];
extern const struct avb_cfg_key avb_run_cfg_keys[];
int avb_kinect_cfg_validate(const void *kinect_settings, const char *file);

struct avb_settings {
#define AVB_SECTION(name, type, keys, validate, help) type name;
#include "app/settings.def"
#undef AVB_SECTION
};

extern const struct avb_cfg_section avb_settings_sections[];
extern const size_t avb_settings_nsections;

/* The settings file when none is given (core/paths.h): $AVATARBOX_CONFIG if set, else
 * /etc/avatarbox/avatarbox.conf (an installed binary) or the checkout's config/avatarbox.conf,
 * whichever exists first; NULL (logged at info with every place looked in) = the defaults. */
const char *avb_settings_default_path(void);
/* Documented defaults only. 0 or -EINVAL (a schema bug, logged). */
int avb_settings_defaults(struct avb_settings *s);
/* Defaults, then the file at path (NULL = defaults only). 0, -EINVAL (each bad line logged) or -errno.
 * With AVATARBOX_DATA_DIR set, the file's [faces] models, [blend] basis and [run] capture are
 * emptied (logged): the environment comes before the settings file (core/paths.h). */
int avb_settings_load(struct avb_settings *s, const char *path);
/* One "section.key=value" override (e.g. from --set). */
int avb_settings_set(struct avb_settings *s, const char *assignment);
/* Applies [log] level unless AVATARBOX_LOG is set (the environment wins). */
void avb_settings_apply_log(const struct avb_settings *s);
#endif
