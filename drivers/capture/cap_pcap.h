/* SPDX-License-Identifier: Apache-2.0 */
/* cap_pcap.h — classic pcap files of usbmon records (LINKTYPE_USB_LINUX_MMAPPED = 220), exactly what
 * dumpcap/tshark write from usbmon, read and written by our own code (no libpcap in the product).
 *
 * Reader: the file is mapped read-only; records are visited in order without copying (event.data
 * points into the mapping and stays valid until cap_pcap_close; in window mode, see
 * cap_pcap_set_window, until the next call). Every length is bound-checked: a
 * truncated record, a foreign link type or a bad magic gives -EINVAL with a message naming the file,
 * the record number and the byte offset. Both byte orders and both µs/ns magics are accepted.
 * Writer: buffered, one record per usb_event; thread-safe (one mutex) so several USB threads can tee
 * into one file; fixed buffer allocated at open. The records go to a temporary file PATH.tmp.PID
 * beside PATH, which cap_pcap_finish syncs and renames onto PATH (cap_pcap_discard removes it):
 * PATH is never seen half-written and an existing PATH stays intact until a recording is complete.
 * A PATH that is a device or FIFO (/dev/full, a pipe) is written directly. */
#ifndef AVB_CAP_PCAP_H
#define AVB_CAP_PCAP_H
#include <stddef.h>
#include <stdint.h>
#include "usb/usb_event.h"

#define CAP_LINKTYPE_USB_LINUX_MMAPPED 220
#define CAP_USBMON_HDR_LEN 64
#define CAP_MAX_ISO_PER_RECORD 128 /* kernel ISODESC_MAX */

struct cap_reader;

/* Opens and validates the global header. 0 or -errno (-ENOENT, -EINVAL with a logged reason). */
int cap_pcap_open(const char *path, struct cap_reader **out);
void cap_pcap_close(struct cap_reader *r);
/* Decodes the next record into *ev (iso descriptors into the reader's own array, valid until the
 * next call). Returns 1 for a record, 0 at a clean end of file, -EINVAL for a damaged record
 * (logged with record index and offset). */
int cap_pcap_next(struct cap_reader *r, struct usb_event *ev);
/* Rewinds to the first record. */
void cap_pcap_rewind(struct cap_reader *r);
/* Index of the record last returned (0-based) and its byte offset in the file. */
size_t cap_pcap_record_index(const struct cap_reader *r);
size_t cap_pcap_record_offset(const struct cap_reader *r);
const char *cap_pcap_path(const struct cap_reader *r);

struct cap_writer;

/* snaplen 0 means 0x40000 (no record of ours is larger). */
int cap_pcap_create(const char *path, uint32_t snaplen, struct cap_writer **out);
/* Appends one record. ev->data must hold what usbmon would capture for that event (nothing for an
 * IN submit or an OUT completion). Returns 0 or -errno (-EIO on a write error, logged once). */
int cap_pcap_write(struct cap_writer *w, const struct usb_event *ev);
/* Flushes, syncs, closes and renames the temporary file onto the path; returns the first write
 * error seen, if any (then the temporary file is removed and the path left as it was). */
int cap_pcap_finish(struct cap_writer *w);
/* Closes and removes the temporary file: the path is left as it was (nothing worth keeping). */
void cap_pcap_discard(struct cap_writer *w);
/* A usb_tap_fn that writes into the cap_writer passed as ctx (for `avatarbox record`). */
void cap_pcap_tap(void *ctx, const struct usb_event *ev);

/* Additions (additive to the contract above). */
#define CAP_PCAP_BIG_ENDIAN 0x1u /* write a big-endian file (all headers swapped), for reader tests */
#define CAP_PCAP_NSEC 0x2u       /* nanosecond magic 0xA1B23C4D (record ts in ns) */
#define CAP_PCAP_NO_CLOBBER 0x4u /* refuse (-EEXIST, logged) when the path exists, at create and at the rename */
#define CAP_PCAP_BUF_BYTES (1u << 20) /* writer buffer: > the largest record (16 + 64 + 2048 + 0x40000) */
/* cap_pcap_create with flags (CAP_PCAP_*). cap_pcap_create(p, s, o) == cap_pcap_create_ex(p, s, 0, o). */
int cap_pcap_create_ex(const char *path, uint32_t snaplen, unsigned flags, struct cap_writer **out);
/* Records appended so far (the index the next record will get). */
uint64_t cap_pcap_written(const struct cap_writer *w);
/* Lenient reading (the replay shim): a damaged record is reported once as a warning naming the
 * file, the record and its offset, and reading goes on at the next intact record (the next offset
 * where a record header and its usbmon header agree: both timestamps, len_cap = incl_len - 64, and
 * the record after it agrees too), or ends when there is none (a recording cut off by a crash).
 * Records after a resynchronisation are numbered as if the damaged span were one record. */
void cap_pcap_set_lenient(struct cap_reader *r, int on);
/* Damaged spans seen so far (lenient mode), with the first one's record index and offset and the
 * bytes skipped in all. */
size_t cap_pcap_damage(const struct cap_reader *r, size_t *first_index, size_t *first_offset, size_t *bytes);
/* Window mode (the replay shim, captures of any size): the whole-file mapping is dropped and from
 * here on the file is read (pread) into a buffer of max(bytes, the largest record read) allocated
 * here, so the resident memory stays bounded whatever the file's size and reading causes no page
 * faults; event.data is then valid only until the next call on the reader. 0 or -ENOMEM (logged).
 * bytes = 0 changes nothing. */
int cap_pcap_set_window(struct cap_reader *r, size_t bytes);
/* Window mode only: on = 0, iso records come without their payload (event.data NULL, data_len
 * and the descriptors as recorded, the bytes at cap_pcap_data_offset): only the headers and
 * descriptors are read, a few hundred bytes a record instead of ~30 kB (an index of a capture). */
void cap_pcap_set_iso_data(struct cap_reader *r, int on);
/* File offset of the data of the record last returned (event.data), 0 when it had none. */
size_t cap_pcap_data_offset(const struct cap_reader *r);
/* Reader facts from the global header. */
uint32_t cap_pcap_snaplen(const struct cap_reader *r);
int cap_pcap_is_nsec(const struct cap_reader *r);
int cap_pcap_is_swapped(const struct cap_reader *r);

/* Hot-plug event records (docs/capture-format.md, "Hot-plug events"): one usbmon 'C' record on
 * the device's default control endpoint (xfer_type 2, epnum 0x00, its bus and address) with no
 * setup, no data, length 0 and no 'S' before it (older readers skip it as the completion of a
 * submit made before the capture started), told apart by its URB id:
 *   CAP_HOTPLUG_ID_LEFT      the device left the bus (status -ENODEV, -19)
 *   CAP_HOTPLUG_ID_RETURNED  the device is back on the bus and enumerates (status 0)
 * The ids read "hotplug-" then 'L' / 'R' as big-endian ASCII (tshark shows them as the URB id). */
#define CAP_HOTPLUG_ID_LEFT 0x686f74706c75674cull     /* "hotplugL" */
#define CAP_HOTPLUG_ID_RETURNED 0x686f74706c756752ull /* "hotplugR" */
enum cap_hotplug_kind { CAP_HOTPLUG_NONE = 0, CAP_HOTPLUG_LEFT = 1, CAP_HOTPLUG_RETURNED = 2 };
static inline int cap_hotplug_kind(const struct usb_event *ev)
{
    if (ev->type != 'C' || ev->xfer_type != USB_XFER_CONTROL || ev->has_setup || (ev->endpoint & 0x7f)) return CAP_HOTPLUG_NONE;
    return ev->urb_id == CAP_HOTPLUG_ID_LEFT ? CAP_HOTPLUG_LEFT : ev->urb_id == CAP_HOTPLUG_ID_RETURNED ? CAP_HOTPLUG_RETURNED
                                                                                                : CAP_HOTPLUG_NONE;
}
#endif
