/* SPDX-License-Identifier: Apache-2.0 */
/* settings.c — the schema of [log], [kinect] and [run], and the section list of settings.def. */
#include "app/settings.h"
#include "core/bytes.h"
#include "core/log.h"
#include "core/paths.h"
#include <errno.h>
#include <limits.h>
#include <stdlib.h>

static const char *const log_levels[] = { "error", "warn", "info", "debug", "trace", NULL };

const struct avb_cfg_key avb_log_cfg_keys[] = {
    AVB_CFG_ENUM(struct avb_log_settings, level, log_levels, NULL, "info", "messages at this level and more severe are written"),
    { 0 },
};

static const char *const depth_formats[] = { "11bit", "10bit", NULL };
static const char *const video_formats[] = { "bayer", "ir", NULL };
static const char *const damaged_modes[] = { "drop", "mark", NULL };
static const char *const led_names[] = { "keep", "off", "green", "red", "yellow", "blink_green", "blink_red_yellow", NULL };
static const int led_codes[] = { AVB_LED_KEEP, 0, 1, 2, 3, 4, 6 }; /* SET_LED codes, kinect-v1-protocol.md */

#define KS struct avb_kinect_settings
const struct avb_cfg_key avb_kinect_cfg_keys[] = {
    AVB_CFG_STRING(KS, serial, "", "serial number of the Kinect to open; empty = the index-th one found"),
    AVB_CFG_INT(KS, index, 0, 15, "0", "which Kinect to open when serial is empty, in bus enumeration order"),
    AVB_CFG_ENUM(KS, depth_format, depth_formats, NULL, "11bit", "depth stream packing: 11bit (register 0x12 = 3) or 10bit (0x12 = 2)"),
    AVB_CFG_ENUM(KS, video_format, video_formats, NULL, "bayer", "video stream: bayer (GRBG colour, 640x480) or ir (10-bit packed, 640x488)"),
    /* libfreenect's Linux default is 16 x 16 (src/usb_libusb10.h) */
    AVB_CFG_INT(KS, transfers, 1, 64, "16", "isochronous transfers kept in flight per stream"),
    AVB_CFG_INT(KS, packets_per_transfer, 8, 256, "16", "iso packets per transfer, a multiple of 8; transfers x packets <= 1000"),
    AVB_CFG_INT(KS, frame_slots, 2, 16, "4", "frame buffers per stream, carved from the arena at start"),
    AVB_CFG_ENUM(KS, damaged_frames, damaged_modes, NULL, "mark", "frames with lost packets: deliver them with the lost rows marked \"no reading\" (mark), or drop them"),
    AVB_CFG_ENUM(KS, led, led_names, led_codes, "green", "LED state while running (keep = do not touch it)"),
    AVB_CFG_INT(KS, reconnect_timeout_s, 0, 86400, "60", "after the Kinect left mid-stream: keep running (\"sensor lost\" on every output) and reopen it when it is back, for at most this many seconds, then exit with status 3; 0 = exit 3 at once"),
    { 0 },
};
#undef KS

/* Cross-field rule from libfreenect's src/usb_libusb10.h: packets x transfers <= 1000, packets % 8 == 0. */
int avb_kinect_cfg_validate(const void *p, const char *file)
{
    const struct avb_kinect_settings *k = p;
    int bad = 0;
    if (k->packets_per_transfer % 8) {
        LOG_E("config", "%s: [kinect] packets_per_transfer = %d is not a multiple of 8", file, k->packets_per_transfer);
        bad = 1;
    }
    if (k->transfers * k->packets_per_transfer > 1000) {
        LOG_E("config", "%s: [kinect] transfers x packets_per_transfer = %d x %d exceeds 1000", file, k->transfers,
              k->packets_per_transfer);
        bad = 1;
    }
    return bad ? -EINVAL : 0;
}

static const char *const run_sources[] = { "replay", "kinect", NULL };

#define RS struct avb_run_settings
const struct avb_cfg_key avb_run_cfg_keys[] = {
    AVB_CFG_ENUM(RS, source, run_sources, NULL, "replay", "where frames come from: replay (the capture below, through the replay shim libusb-replay.so) or kinect (a real device over libusb)"),
    AVB_CFG_STRING(RS, capture, "", "usbmon pcap capture replayed through the USB shim when no Kinect is used; empty = default-capture.pcap of $AVATARBOX_DATA_DIR, of the install (share/avatarbox) or of the checkout's build (docs/install.md)"),
    AVB_CFG_INT(RS, stats_interval_ms, 0, 3600000, "1000", "period of the statistics log line in ms; 0 = none"),
    AVB_CFG_INT(RS, max_frames, 0, INT_MAX, "0", "stop after this many depth frames; 0 = until the input ends or a signal"),
    AVB_CFG_INT(RS, idle_timeout_ms, 0, 3600000, "3000", "stop when no frame has arrived for this long (a replay has ended, a cable is out); 0 = never"),
    AVB_CFG_BOOL(RS, realtime, "false", "SCHED_FIFO and mlockall for the loop when permitted; if refused (EPERM) warn and go on"),
    { 0 },
};
#undef RS

const struct avb_cfg_section avb_settings_sections[] = {
#define AVB_SECTION(name, type, keys, validate, help) { #name, keys, offsetof(struct avb_settings, name), help, validate },
#include "app/settings.def"
#undef AVB_SECTION
};
const size_t avb_settings_nsections = AVB_COUNTOF(avb_settings_sections);

const char *avb_settings_default_path(void)
{
    static char path[AVB_PATH_MAX];
    char places[2 * AVB_PATH_MAX];
    int r = avb_path_search(AVB_PATH_CONFIG, NULL, NULL, path, sizeof path, NULL, places, sizeof places);
    if (r == 0) return path;
    if (r == -ENOENT) LOG_I("config", "no settings file (looked in: %s; AVATARBOX_CONFIG is not set): the documented defaults", places);
    return NULL;
}

/* AVATARBOX_DATA_DIR comes before the settings file's data paths (core/paths.h): they are emptied,
 * so the search takes the folder of the environment. */
static void data_dir_over_file(struct avb_settings *s, const char *file)
{
    const char *d = getenv("AVATARBOX_DATA_DIR");
    if (!d || !*d) return;
    struct { char *v; const char *key; } keys[] = {
        { s->faces.models, "[faces] models" }, { s->blend.basis, "[blend] basis" }, { s->run.capture, "[run] capture" } };
    for (size_t i = 0; i < AVB_COUNTOF(keys); i++) {
        if (!keys[i].v[0]) continue;
        LOG_I("config", "%s: %s = %s is left for AVATARBOX_DATA_DIR=%s", file, keys[i].key, keys[i].v, d);
        keys[i].v[0] = 0;
    }
}

int avb_settings_defaults(struct avb_settings *s)
{
    return avb_config_defaults(avb_settings_sections, avb_settings_nsections, s);
}

int avb_settings_load(struct avb_settings *s, const char *path)
{
    if (!path) return avb_settings_defaults(s);
    int r = avb_config_load(path, avb_settings_sections, avb_settings_nsections, s);
    if (!r) data_dir_over_file(s, path);
    return r;
}

int avb_settings_set(struct avb_settings *s, const char *assignment)
{
    return avb_config_set(assignment, "--set", avb_settings_sections, avb_settings_nsections, s);
}

void avb_settings_apply_log(const struct avb_settings *s)
{
    const char *e = getenv("AVATARBOX_LOG");
    if (e && *e && avb_log_parse_level(e) >= 0) return;
    avb_log_set_level(s->log.level);
}
