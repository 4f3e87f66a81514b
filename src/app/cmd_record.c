/* SPDX-License-Identifier: Apache-2.0 */
/* cmd_record.c — `avatarbox record OUT.pcap`: records a Kinect through our own driver into
 * a classic pcap of usbmon records (LINKTYPE_USB_LINUX_MMAPPED), the format dumpcap/tshark write
 * from usbmon, so `avatarbox run --capture`, `dump` and tshark all read it.
 * Every control, bulk and isochronous transfer our driver makes is teed to the file by the USB
 * seam's tap. libusb enumerates from sysfs, which usbmon never sees, so before opening the camera
 * the recorder reads the descriptors of the Kinect's devices (device, configuration, strings) with
 * ordinary GET_DESCRIPTOR requests: the capture then carries everything a replay needs to
 * enumerate them, exactly as a usbmon capture started before plugging the Kinect in would.
 * Stops after --frames N depth frames, --seconds S, or on SIGINT/SIGTERM. --capture FILE records
 * from a replay instead of a device (for tests: a recorded replay must replay identically).
 * When the Kinect leaves and comes back while recording, the recording goes on across the
 * reconnect and carries the hot-plug records (on_hotplug) a replay needs to do the same.
 * The records go to a temporary file renamed onto OUT.pcap at the end (cap_pcap.h): when no Kinect
 * can be opened nothing is written, and an existing OUT.pcap is refused unless --force. */
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "app/appliance.h"
#include "app/commands.h"
#include "app/replay_exec.h"
#include "capture/cap_pcap.h"
#include "core/bytes.h"
#include "core/log.h"
#include "core/sig.h"

static void usage(FILE *f)
{
    fprintf(f, "usage: avatarbox record OUT.pcap [--frames N] [--seconds S] [--capture FILE] [--config FILE]\n"
               "                        [--set SECTION.KEY=VALUE]... [--force]\n"
               "  records the Kinect (kinect.serial / kinect.index) through our driver; --capture records\n"
               "  a replay of FILE instead (no device needed); --force overwrites an existing OUT.pcap\n");
}

/* The standard descriptors of one device, read before the camera is opened, as enumeration does. */
static int record_descriptors(struct usb_ctx *usb, const struct usb_dev_info *info)
{
    struct usb_dev *d;
    int r = usb_open(usb, info, &d);
    if (r) { LOG_E("record", "cannot open %04x:%04x: %s", info->vid, info->pid, usb_strerror(r)); return r; }
    r = usb_record_descriptors(d);
    if (r) LOG_E("record", "%04x:%04x: descriptors: %s", info->vid, info->pid, usb_strerror(r));
    usb_close(d);
    return r;
}

static int pre_open(void *tapctx, struct usb_ctx *usb, const struct avb_settings *s)
{
    (void)tapctx;
    struct kin_desc k[KIN_MAX_DEVICES];
    int n = kin_list(usb, k, KIN_MAX_DEVICES);
    if (n < 0) return n;
    if (n > KIN_MAX_DEVICES) n = KIN_MAX_DEVICES;
    for (int i = 0; i < n; i++) {
        int chosen = s->kinect.serial[0] ? !strcmp(k[i].serial, s->kinect.serial) : i == s->kinect.index;
        if (!chosen) continue;
        int r = 0;
        if (k[i].has_motor) r = record_descriptors(usb, &k[i].motor);
        if (!r && k[i].has_audio) r = record_descriptors(usb, &k[i].audio);
        if (!r) r = record_descriptors(usb, &k[i].camera);
        return r;
    }
    return 0; /* kin_open reports the missing device */
}

/* The Kinect left / streams again: one hot-plug record per device (docs/capture-format.md,
 * "Hot-plug events"), so a replay of the recording leaves and comes back where the device did. The
 * "returned" records are written once the reopen succeeded, before the new streams' first
 * completion (the event thread resumes after this call); the camera commands of the reopen are
 * before them in the file, which a replay matches regardless of their position. */
static void on_hotplug(void *tapctx, const struct kin_desc *d, int returned)
{
    struct cap_writer *w = tapctx;
    const struct usb_dev_info *devs[3] = { d->has_motor ? &d->motor : NULL, d->has_audio ? &d->audio : NULL, &d->camera };
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    for (int i = 0; i < 3; i++) {
        if (!devs[i]) continue;
        struct usb_event ev;
        memset(&ev, 0, sizeof ev);
        ev.urb_id = returned ? CAP_HOTPLUG_ID_RETURNED : CAP_HOTPLUG_ID_LEFT;
        ev.type = 'C';
        ev.xfer_type = USB_XFER_CONTROL;
        ev.devnum = devs[i]->address;
        ev.busnum = devs[i]->bus;
        ev.status = returned ? 0 : -ENODEV;
        ev.ts_sec = ts.tv_sec;
        ev.ts_usec = (int32_t)(ts.tv_nsec / 1000);
        cap_pcap_write(w, &ev);
    }
}

int cmd_record(int argc, char **argv)
{
    static const struct option opts[] = {
        { "frames", required_argument, NULL, 'n' }, { "seconds", required_argument, NULL, 't' },
        { "capture", required_argument, NULL, 'p' }, { "config", required_argument, NULL, 'c' },
        { "set", required_argument, NULL, 's' }, { "force", no_argument, NULL, 'f' },
        { "help", no_argument, NULL, 'h' }, { 0 } };
    const char *config = NULL, *capture = NULL, *sets[32];
    int nsets = 0, opt, force = 0;
    long frames = 0;
    double seconds = 0;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "n:t:p:c:s:fh", opts, NULL)) != -1) {
        char *e = NULL;
        switch (opt) {
        case 'n': frames = strtol(optarg, &e, 10); if (*e || frames < 1) { fprintf(stderr, "avatarbox record: --frames: '%s' is not a positive count\n", optarg); return 2; } break;
        case 't': seconds = strtod(optarg, &e); if (*e || seconds <= 0) { fprintf(stderr, "avatarbox record: --seconds: '%s' is not a positive number\n", optarg); return 2; } break;
        case 'p': capture = optarg; break;
        case 'c': config = optarg; break;
        case 's':
            if (nsets == (int)AVB_COUNTOF(sets)) { fprintf(stderr, "avatarbox record: too many --set\n"); return 2; }
            sets[nsets++] = optarg;
            break;
        case 'f': force = 1; break;
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 2;
        }
    }
    if (argc - optind != 1) { usage(stderr); return 2; }
    const char *out = argv[optind];
    if (!force && access(out, F_OK) == 0) {
        fprintf(stderr, "avatarbox record: %s exists, not overwritten (--force overwrites it)\n", out);
        return 1;
    }
    if (!config) config = avb_settings_default_path(); /* NULL: none found, the defaults */
    static struct avb_settings s;
    if (avb_settings_load(&s, config)) return 1;
    for (int i = 0; i < nsets; i++)
        if (avb_settings_set(&s, sets[i])) return 2;
    s.run.max_frames = (int)frames;
    if (seconds > 0 && !frames) s.run.max_frames = (int)(seconds * 30.0 + 0.5); /* 30 depth frames/s */
    s.faces.enabled = false; /* recording needs every USB event, not the face stages' CPU */
    avb_settings_apply_log(&s);
    if (capture && avb_replay_exec(capture, "1", argv - 1) != 0) return 1;
    struct cap_writer *w;
    if (cap_pcap_create_ex(out, 0, force ? 0 : CAP_PCAP_NO_CLOBBER, &w)) return 1;
    if (avb_sig_install()) { cap_pcap_discard(w); return 1; }
    static struct avb_app app;
    struct avb_app_io io = { .tap = cap_pcap_tap, .tapctx = w, .pre_open = pre_open, .on_hotplug = on_hotplug };
    int r = avb_app_open(&app, &s, &io);
    if (r) { /* no device opened: nothing worth keeping, OUT stays as it was */
        avb_app_close(&app);
        cap_pcap_discard(w);
        fprintf(stderr, "avatarbox record: nothing recorded, %s not written\n", out);
        return 1;
    }
    r = avb_app_run(&app, NULL, 1);
    avb_app_close(&app);  /* the stop sequence and the cancelled transfers are recorded too */
    int wr = cap_pcap_finish(w);
    if (wr) LOG_E("record", "%s: %s", out, strerror(-wr));
    else fprintf(stderr, "avatarbox record: %u depth and %u video frames into %s\n", app.stats.depth_frames,
                 app.stats.video_frames, out);
    return (r && r != -ENODEV) || wr ? 1 : 0;
}
