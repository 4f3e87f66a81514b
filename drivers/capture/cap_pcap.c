/* SPDX-License-Identifier: Apache-2.0 */
/* cap_pcap.c — classic pcap files of usbmon records (link type 220): mmap reader and buffered
 * writer. Layout: docs/capture-format.md and docs/reference/usbmon-pcap.md. */
#include "capture/cap_pcap.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdarg.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/bytes.h"
#include "core/log.h"

#define PCAP_MAGIC_US 0xA1B2C3D4u   /* libpcap, microsecond timestamps */
#define PCAP_MAGIC_NS 0xA1B23C4Du   /* libpcap, nanosecond timestamps */
#define PCAPNG_MAGIC 0x0A0D0D0Au    /* pcapng section header block type */
#define GHDR_LEN 24
#define RHDR_LEN 16
#define ISODESC_LEN 16
#define DEFAULT_SNAPLEN 0x40000u    /* dumpcap's default, larger than any usbmon record we write */

/* ---------------------------------------------------------------- byte access */
/* The file's byte order: swap / be set = big-endian (core/bytes.h does the work). */
static uint16_t ld16(const uint8_t *p, int swap) { return swap ? avb_be16(p) : avb_le16(p); }
static uint32_t ld32(const uint8_t *p, int swap) { return swap ? avb_be32(p) : avb_le32(p); }
static uint64_t ld64(const uint8_t *p, int swap) { return swap ? avb_be64(p) : avb_le64(p); }
static void st16(uint8_t *p, uint16_t v, int be) { if (be) avb_put_be16(p, v); else avb_put_le16(p, v); }
static void st32(uint8_t *p, uint32_t v, int be) { if (be) avb_put_be32(p, v); else avb_put_le32(p, v); }
static void st64(uint8_t *p, uint64_t v, int be) { if (be) avb_put_be64(p, v); else avb_put_le64(p, v); }

/* ---------------------------------------------------------------- reader */
struct cap_reader {
    char path[PATH_MAX];
    const uint8_t *map;  /* the whole file, or NULL in window mode */
    size_t size;
    int fd;              /* kept open for the window mode */
    size_t win_bytes;    /* window mode: at least this much of the file mapped at a time, 0 = whole file */
    uint8_t *win;        /* window mode: file bytes [win_off, win_off + win_len), win_cap allocated */
    size_t win_off, win_len, win_cap;
    size_t data_off;     /* file offset of the last record's data */
    int swap, nsec;
    uint32_t snaplen;
    size_t pos;          /* offset of the next record header */
    size_t next_index;   /* index the next record will have */
    size_t last_index, last_offset;
    int lenient;         /* damage: warn, resynchronise on the next intact record */
    int skip_iso_data;   /* window mode: iso payloads not read (cap_pcap_set_iso_data) */
    size_t warned_upto;  /* damage at or before this offset was already reported (rewind, rescan) */
    size_t n_damaged, damaged_bytes, first_damage_index, first_damage_offset;
    struct usb_iso_packet iso[CAP_MAX_ISO_PER_RECORD];
};

static int rec_damage(struct cap_reader *r, const char *why);

/* Every error of a file, formatted once: r NULL while the file header is checked (always fatal),
 * else the damage of the record at r->pos (rec_damage). */
__attribute__((format(printf, 3, 4)))
static int read_error(const char *path, struct cap_reader *r, const char *fmt, ...)
{
    char why[200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, sizeof why, fmt, ap);
    va_end(ap);
    if (r) return rec_damage(r, why);
    LOG_E("capture", "%s: header at offset 0: %s", path, why);
    return -EINVAL;
}
#define hdr_error(path, ...) read_error(path, NULL, __VA_ARGS__)
#define rec_error(r, ...) read_error((r)->path, r, __VA_ARGS__)

int cap_pcap_open(const char *path, struct cap_reader **out)
{
    *out = NULL;
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        int e = errno;
        LOG_E("capture", "%s: cannot open: %s", path, strerror(e));
        return -e;
    }
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        close(fd);
        LOG_E("capture", "%s: not a regular file", path);
        return -EINVAL;
    }
    size_t size = (size_t)st.st_size;
    if (size < GHDR_LEN) {
        close(fd);
        return hdr_error(path, "file is %zu bytes, shorter than the %d-byte pcap header", size, GHDR_LEN);
    }
    const uint8_t *map = mmap(NULL, size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (map == MAP_FAILED) {
        int e = errno;
        close(fd);
        LOG_E("capture", "%s: mmap: %s", path, strerror(e));
        return -e;
    }
    uint32_t magic = ld32(map, 0);
    int swap = 0, nsec = 0, rc = 0;
    if (magic == PCAP_MAGIC_US) swap = 0;
    else if (magic == __builtin_bswap32(PCAP_MAGIC_US)) swap = 1;
    else if (magic == PCAP_MAGIC_NS) nsec = 1;
    else if (magic == __builtin_bswap32(PCAP_MAGIC_NS)) swap = 1, nsec = 1;
    else if (magic == PCAPNG_MAGIC)
        rc = hdr_error(path, "pcapng file (block type 0x%08x), not classic pcap: convert with editcap -F pcap", magic);
    else
        rc = hdr_error(path, "bad magic 0x%08x (not a pcap file)", magic);
    uint32_t link = 0, snap = 0;
    if (!rc) {
        uint16_t vmaj = ld16(map + 4, swap), vmin = ld16(map + 6, swap);
        snap = ld32(map + 16, swap);
        link = ld32(map + 20, swap) & 0x0FFFFFFFu; /* upper bits: FCS length flags */
        if (vmaj != 2)
            rc = hdr_error(path, "pcap version %u.%u, expected 2.4", vmaj, vmin);
        else if (link == 189)
            rc = hdr_error(path, "link type %u (LINKTYPE_USB_LINUX, 48-byte header), expected %u (USB_LINUX_MMAPPED)", link, CAP_LINKTYPE_USB_LINUX_MMAPPED);
        else if (link != CAP_LINKTYPE_USB_LINUX_MMAPPED)
            rc = hdr_error(path, "link type %u is not usbmon, expected %u (USB_LINUX_MMAPPED)", link, CAP_LINKTYPE_USB_LINUX_MMAPPED);
    }
    struct cap_reader *r = rc ? NULL : calloc(1, sizeof *r);
    if (!r) {
        munmap((void *)map, size);
        close(fd);
        return rc ? rc : -ENOMEM;
    }
    *r = (struct cap_reader){ .map = map, .size = size, .fd = fd, .swap = swap, .nsec = nsec, .snaplen = snap };
    snprintf(r->path, sizeof r->path, "%s", path);
    cap_pcap_rewind(r);
    *out = r;
    return 0;
}

void cap_pcap_close(struct cap_reader *r)
{
    if (!r) return;
    if (r->map) munmap((void *)r->map, r->size);
    free(r->win);
    close(r->fd);
    free(r);
}

/* The file bytes [off, off + len) (within the file): a pointer into the whole mapping, or in window
 * mode into the window buffer, refilled first (pread: no page faults, nothing stays mapped) when it
 * does not hold them (then earlier pointers are stale). NULL when they cannot be read. */
static const uint8_t *file_at(struct cap_reader *r, size_t off, size_t len)
{
    if (r->map) return r->map + off;
    if (r->win && off >= r->win_off && off + len <= r->win_off + r->win_len) return r->win + (off - r->win_off);
    size_t n = r->win_bytes > len ? r->win_bytes : len;
    if (n > r->size - off) n = r->size - off;
    if (n > r->win_cap) { /* a record larger than the window: the buffer grows to it */
        uint8_t *b = realloc(r->win, n);
        if (!b) { LOG_E("capture", "%s: no memory for a %zu-byte record at offset %zu", r->path, len, off); return NULL; }
        r->win = b;
        r->win_cap = n;
    }
    r->win_len = 0;
    size_t got = 0;
    while (got < n) {
        ssize_t k = pread(r->fd, r->win + got, n - got, (off_t)(off + got));
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) break;
        got += (size_t)k;
    }
    if (got < len) {
        LOG_E("capture", "%s: cannot read %zu bytes at offset %zu: %s", r->path, len, off,
              got < n && errno ? strerror(errno) : "the file is shorter than it was");
        return NULL;
    }
    r->win_off = off;
    r->win_len = got;
    return r->win;
}

int cap_pcap_set_window(struct cap_reader *r, size_t bytes)
{
    if (!bytes || !r->map) return 0;
    r->win_bytes = bytes;
    munmap((void *)r->map, r->size);
    r->map = NULL;
    return file_at(r, 0, GHDR_LEN) ? 0 : -ENOMEM;
}

size_t cap_pcap_data_offset(const struct cap_reader *r) { return r->data_off; }

void cap_pcap_set_iso_data(struct cap_reader *r, int on) { r->skip_iso_data = !on && !r->map; }

void cap_pcap_rewind(struct cap_reader *r)
{
    r->pos = GHDR_LEN;
    r->next_index = 0;
    r->last_index = 0;
    r->last_offset = GHDR_LEN;
}

size_t cap_pcap_record_index(const struct cap_reader *r) { return r->last_index; }
size_t cap_pcap_record_offset(const struct cap_reader *r) { return r->last_offset; }
const char *cap_pcap_path(const struct cap_reader *r) { return r->path; }
uint32_t cap_pcap_snaplen(const struct cap_reader *r) { return r->snaplen; }
int cap_pcap_is_nsec(const struct cap_reader *r) { return r->nsec; }
int cap_pcap_is_swapped(const struct cap_reader *r) { return r->swap; }

/* Does a plausible record start at off? Its 16-byte header and usbmon header agree with each other
 * (both carry the timestamp, len_cap matches incl_len), and the record fits in the file. */
static int plausible_record(struct cap_reader *r, size_t off)
{
    if (off + RHDR_LEN + CAP_USBMON_HDR_LEN > r->size) return 0;
    const uint8_t *p = file_at(r, off, RHDR_LEN + CAP_USBMON_HDR_LEN);
    if (!p) return 0;
    const uint8_t *h = p + RHDR_LEN;
    uint32_t incl = ld32(p + 8, r->swap), orig = ld32(p + 12, r->swap);
    if (incl < CAP_USBMON_HDR_LEN || incl > r->size - off - RHDR_LEN || orig < incl) return 0;
    if (r->snaplen && incl > r->snaplen) return 0;
    if (h[8] != 'S' && h[8] != 'C' && h[8] != 'E') return 0;
    if (h[9] > USB_XFER_BULK) return 0;
    if (ld32(p, r->swap) != (uint32_t)ld64(h + 16, r->swap)) return 0;            /* ts_sec twice */
    uint32_t us = ld32(p + 4, r->swap), hus = ld32(h + 24, r->swap);
    if (us != hus && us != hus * 1000u) return 0;                                  /* ts_usec (ns files: x1000) */
    uint32_t len_cap = ld32(h + 36, r->swap);
    if (incl == orig && len_cap != incl - CAP_USBMON_HDR_LEN) return 0;
    return 1;
}

/* The next offset after from where a plausible record starts and is followed by another one (or
 * by the end of the file); 0 when there is none. */
static size_t resync(struct cap_reader *r, size_t from)
{
    for (size_t o = from; o + RHDR_LEN + CAP_USBMON_HDR_LEN <= r->size; o++) {
        if (!plausible_record(r, o)) continue;
        const uint8_t *q = file_at(r, o, RHDR_LEN);
        if (!q) return 0;
        size_t next = o + RHDR_LEN + ld32(q + 8, r->swap);
        if (next == r->size || plausible_record(r, next)) return o;
    }
    return 0;
}

/* A damaged record: strict, the file is not read further; lenient, warned once, resynchronised. */
static int rec_damage(struct cap_reader *r, const char *why)
{
    if (!r->lenient) {
        LOG_E("capture", "%s: record %zu at offset %zu: %s", r->path, r->next_index, r->pos, why);
        r->pos = r->size; /* a damaged file is not read further */
        return -EINVAL;
    }
    size_t at = r->pos, next = resync(r, at + 1);
    int report = r->warned_upto == 0 || at > r->warned_upto;
    if (report) {
        if (!r->n_damaged) { r->first_damage_index = r->next_index; r->first_damage_offset = at; }
        r->n_damaged++;
        r->damaged_bytes += (next ? next : r->size) - at;
        r->warned_upto = at;
        if (next)
            LOG_W("capture", "%s: record %zu at offset %zu: %s; %zu damaged bytes skipped, going on at offset %zu",
                  r->path, r->next_index, at, why, next - at, next);
        else
            LOG_W("capture", "%s: record %zu at offset %zu: %s; the rest of the file (%zu bytes) is unusable, "
                  "the %zu records before it are used", r->path, r->next_index, at, why, r->size - at, r->next_index);
    }
    r->pos = next ? next : r->size;
    r->next_index++;
    return 0; /* the caller reads on */
}

/* Decodes the usbmon header at h (avail = bytes after it, cut = record cut by snaplen). */
static int decode_usbmon(struct cap_reader *r, const uint8_t *h, uint32_t avail, int cut, struct usb_event *ev)
{
    int sw = r->swap;
    memset(ev, 0, sizeof *ev);
    ev->urb_id = ld64(h, sw);
    ev->type = (char)h[8];
    ev->xfer_type = h[9];
    ev->endpoint = h[10];
    ev->devnum = h[11];
    ev->busnum = ld16(h + 12, sw);
    char flag_setup = (char)h[14], flag_data = (char)h[15];
    ev->ts_sec = (int64_t)ld64(h + 16, sw);
    ev->ts_usec = (int32_t)ld32(h + 24, sw);
    ev->status = (int32_t)ld32(h + 28, sw);
    ev->length = ld32(h + 32, sw);
    uint32_t len_cap = ld32(h + 36, sw);
    ev->interval = (int32_t)ld32(h + 48, sw);
    ev->start_frame = (int32_t)ld32(h + 52, sw);
    ev->xfer_flags = ld32(h + 56, sw);
    uint32_t ndesc = ld32(h + 60, sw);

    if (ev->type != 'S' && ev->type != 'C' && ev->type != 'E')
        return rec_error(r, "unknown usbmon event type 0x%02x", (unsigned)h[8]);
    if (ev->xfer_type > USB_XFER_BULK)
        return rec_error(r, "unknown transfer type %u", ev->xfer_type);
    if (!cut && len_cap != avail)
        return rec_error(r, "usbmon len_cap %u but %u bytes follow the header", len_cap, avail);
    if (cut && len_cap < avail)
        return rec_error(r, "usbmon len_cap %u smaller than the %u bytes captured", len_cap, avail);
    if (ev->xfer_type != USB_XFER_ISO && ndesc != 0)
        return rec_error(r, "ndesc %u on a non-isochronous record", ndesc);
    if (ndesc > CAP_MAX_ISO_PER_RECORD)
        return rec_error(r, "ndesc %u exceeds the kernel limit %u", ndesc, CAP_MAX_ISO_PER_RECORD);
    if ((uint64_t)ndesc * ISODESC_LEN > avail)
        return rec_error(r, "ndesc %u needs %u descriptor bytes, record has %u", ndesc, ndesc * ISODESC_LEN, avail);
    uint32_t dlen = avail - ndesc * ISODESC_LEN;
    if (flag_data != 0 && dlen != 0)
        return rec_error(r, "data flag '%c' (no data) but %u data bytes", flag_data, dlen);
    if (ev->type == 'S' && ev->xfer_type == USB_XFER_CONTROL && flag_setup == 0) {
        ev->has_setup = 1;
        memcpy(ev->setup, h + 40, 8); /* wire order, never swapped */
    }
    if (ev->xfer_type == USB_XFER_ISO)
        ev->iso_error_count = (int32_t)ld32(h + 40, sw);
    const uint8_t *d = h + 64;
    for (uint32_t i = 0; i < ndesc; i++, d += ISODESC_LEN) {
        struct usb_iso_packet *p = &r->iso[i];
        p->status = (int32_t)ld32(d, sw);
        p->offset = ld32(d + 4, sw);
        p->length = ld32(d + 8, sw);
        if (!cut && ev->type == 'C' && flag_data == 0 && p->length &&
            (uint64_t)p->offset + p->length > dlen)
            return rec_error(r, "iso descriptor %u: offset %u + length %u beyond the %u data bytes",
                             i, p->offset, p->length, dlen);
    }
    ev->n_iso = ndesc;
    ev->iso = ndesc ? r->iso : NULL;
    ev->data = dlen && !(r->skip_iso_data && ev->xfer_type == USB_XFER_ISO) ? d : NULL;
    ev->data_len = dlen;
    return 1;
}

/* The bytes of the record at pos (incl after its 16-byte header) to read: all of it, or without
 * the payload of an iso record when those are skipped (the usbmon header says the type and the
 * descriptor count; a header that cannot be read is left to the full read to report). */
static size_t record_bytes(struct cap_reader *r, size_t pos, uint32_t incl)
{
    size_t all = RHDR_LEN + (size_t)incl;
    if (!r->skip_iso_data) return all;
    const uint8_t *h = file_at(r, pos + RHDR_LEN, CAP_USBMON_HDR_LEN);
    if (!h || h[9] != USB_XFER_ISO) return all;
    uint64_t need = RHDR_LEN + CAP_USBMON_HDR_LEN + (uint64_t)ld32(h + 60, r->swap) * ISODESC_LEN;
    return need < all ? (size_t)need : all;
}

/* One attempt at the record at r->pos: 1 decoded, 0 end of file, -EINVAL damaged (strict), 2 damaged
 * and skipped (lenient: r->pos moved on to the next intact record or the end). */
static int next_once(struct cap_reader *r, struct usb_event *ev)
{
    if (r->pos >= r->size) return 0;
    size_t left = r->size - r->pos;
    int rc;
    if (left < RHDR_LEN) {
        rc = rec_error(r, "truncated record header: %zu of %u bytes", left, RHDR_LEN);
        return rc < 0 ? rc : 2;
    }
    const uint8_t *p = file_at(r, r->pos, RHDR_LEN);
    if (!p) { r->pos = r->size; return -ENOMEM; }
    uint32_t incl = ld32(p + 8, r->swap), orig = ld32(p + 12, r->swap);
    if (incl > left - RHDR_LEN)
        rc = rec_error(r, "truncated record: incl_len %u but only %zu bytes left in the file", incl, left - RHDR_LEN);
    else if (incl < CAP_USBMON_HDR_LEN)
        rc = rec_error(r, "incl_len %u shorter than the %u-byte usbmon header", incl, CAP_USBMON_HDR_LEN);
    else if (r->snaplen && incl > r->snaplen)
        rc = rec_error(r, "incl_len %u exceeds the file's snaplen %u", incl, r->snaplen);
    else if (orig < incl)
        rc = rec_error(r, "orig_len %u smaller than incl_len %u", orig, incl);
    else if (!(p = file_at(r, r->pos, record_bytes(r, r->pos, incl)))) {
        r->pos = r->size;
        return -ENOMEM;
    } else {
        const uint8_t *h = p + RHDR_LEN;
        if (h[8] == '@') { /* ring filler */
            r->pos += RHDR_LEN + incl;
            r->next_index++;
            return 2;
        }
        size_t at = r->pos;
        rc = decode_usbmon(r, h, incl - CAP_USBMON_HDR_LEN, incl < orig, ev);
        if (rc == 1) {
            r->data_off = ev->data_len ? at + RHDR_LEN + CAP_USBMON_HDR_LEN + (size_t)ev->n_iso * ISODESC_LEN : 0;
            r->last_index = r->next_index++;
            r->last_offset = at;
            r->pos += RHDR_LEN + incl;
            return 1;
        }
    }
    return rc < 0 ? rc : 2;
}

int cap_pcap_next(struct cap_reader *r, struct usb_event *ev)
{
    for (;;) {
        int rc = next_once(r, ev);
        if (rc != 2) return rc;
    }
}

void cap_pcap_set_lenient(struct cap_reader *r, int on) { r->lenient = on; }

size_t cap_pcap_damage(const struct cap_reader *r, size_t *first_index, size_t *first_offset, size_t *bytes)
{
    if (first_index) *first_index = r->first_damage_index;
    if (first_offset) *first_offset = r->first_damage_offset;
    if (bytes) *bytes = r->damaged_bytes;
    return r->n_damaged;
}

/* ---------------------------------------------------------------- writer */
struct cap_writer {
    pthread_mutex_t lock;
    int fd;
    int err;
    int be, nsec;
    uint32_t snaplen;
    uint64_t records;
    size_t used;
    int direct;           /* writing straight to path (a device or FIFO), no temporary file */
    int no_clobber;
    char path[PATH_MAX];
    char tmp[PATH_MAX + 32]; /* path.tmp.PID, renamed to path by cap_pcap_finish */
    uint8_t *buf; /* CAP_PCAP_BUF_BYTES */
};

static int flush_locked(struct cap_writer *w)
{
    size_t off = 0;
    while (!w->err && off < w->used) {
        ssize_t n = write(w->fd, w->buf + off, w->used - off);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            w->err = n < 0 ? -errno : -EIO;
            LOG_E("capture", "%s: write failed: %s", w->path, strerror(-w->err));
            break;
        }
        off += (size_t)n;
    }
    w->used = 0;
    return w->err;
}

int cap_pcap_create_ex(const char *path, uint32_t snaplen, unsigned flags, struct cap_writer **out)
{
    *out = NULL;
    if (snaplen == 0) snaplen = DEFAULT_SNAPLEN;
    if (snaplen < CAP_USBMON_HDR_LEN || snaplen > CAP_PCAP_BUF_BYTES - RHDR_LEN) {
        LOG_E("capture", "%s: snaplen %u outside %u..%u", path, snaplen, CAP_USBMON_HDR_LEN, CAP_PCAP_BUF_BYTES - RHDR_LEN);
        return -EINVAL;
    }
    struct cap_writer *w = calloc(1, sizeof *w);
    uint8_t *buf = malloc(CAP_PCAP_BUF_BYTES);
    if (!w || !buf) {
        free(w);
        free(buf);
        return -ENOMEM;
    }
    struct stat st;
    int exists = stat(path, &st) == 0;
    w->direct = exists && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode);
    w->no_clobber = (flags & CAP_PCAP_NO_CLOBBER) != 0;
    if (exists && S_ISDIR(st.st_mode)) {
        LOG_E("capture", "%s: is a directory", path);
        free(w);
        free(buf);
        return -EISDIR;
    }
    if (exists && !w->direct && w->no_clobber) {
        LOG_E("capture", "%s: exists, not overwritten (--force overwrites it)", path);
        free(w);
        free(buf);
        return -EEXIST;
    }
    if (strlen(path) >= sizeof w->path) {
        LOG_E("capture", "%.64s...: path longer than %zu bytes", path, sizeof w->path - 1);
        free(w);
        free(buf);
        return -ENAMETOOLONG;
    }
    snprintf(w->tmp, sizeof w->tmp, "%s.tmp.%d", path, (int)getpid());
    const char *target = w->direct ? path : w->tmp;
    w->fd = open(target, w->direct ? O_WRONLY | O_CLOEXEC : O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (w->fd < 0 && !w->direct && errno == EEXIST) { /* a leftover of a killed writer of this pid */
        unlink(w->tmp);
        w->fd = open(target, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    }
    if (w->fd < 0) {
        int e = errno;
        LOG_E("capture", "%s: cannot create: %s", target, strerror(e));
        free(w);
        free(buf);
        return -e;
    }
    pthread_mutex_init(&w->lock, NULL);
    snprintf(w->path, sizeof w->path, "%s", path);
    w->buf = buf;
    w->be = (flags & CAP_PCAP_BIG_ENDIAN) != 0;
    w->nsec = (flags & CAP_PCAP_NSEC) != 0;
    w->snaplen = snaplen;
    uint8_t *g = w->buf;
    st32(g, w->nsec ? PCAP_MAGIC_NS : PCAP_MAGIC_US, w->be);
    st16(g + 4, 2, w->be);
    st16(g + 6, 4, w->be);
    st32(g + 8, 0, w->be);  /* thiszone */
    st32(g + 12, 0, w->be); /* sigfigs */
    st32(g + 16, snaplen, w->be);
    st32(g + 20, CAP_LINKTYPE_USB_LINUX_MMAPPED, w->be);
    w->used = GHDR_LEN;
    *out = w;
    return 0;
}

int cap_pcap_create(const char *path, uint32_t snaplen, struct cap_writer **out)
{
    return cap_pcap_create_ex(path, snaplen, 0, out);
}

uint64_t cap_pcap_written(const struct cap_writer *w) { return w->records; }

static char data_flag_of(const struct usb_event *ev)
{
    int in = (ev->endpoint & 0x80) != 0;
    if (ev->type == 'E') return 'E';
    if (ev->type == 'S' && in) return '<';
    if (ev->type == 'C' && !in) return '>';
    return 0;
}

int cap_pcap_write(struct cap_writer *w, const struct usb_event *ev)
{
    if (ev->n_iso > CAP_MAX_ISO_PER_RECORD || (ev->n_iso && !ev->iso) ||
        (ev->type != 'S' && ev->type != 'C' && ev->type != 'E')) {
        LOG_E("capture", "%s: event %zu rejected: type 0x%02x, %u iso descriptors", w->path,
              (size_t)w->records, (unsigned)(uint8_t)ev->type, ev->n_iso);
        return -EINVAL;
    }
    char fdata = data_flag_of(ev);
    uint32_t dlen = (fdata == 0 && ev->data) ? ev->data_len : 0;
    uint64_t full = (uint64_t)CAP_USBMON_HDR_LEN + (uint64_t)ISODESC_LEN * ev->n_iso + dlen;
    uint32_t incl = full > w->snaplen ? w->snaplen : (uint32_t)full;
    int be = w->be;

    pthread_mutex_lock(&w->lock);
    if (w->err) {
        pthread_mutex_unlock(&w->lock);
        return w->err;
    }
    if (w->used + RHDR_LEN + incl > CAP_PCAP_BUF_BYTES && flush_locked(w)) {
        pthread_mutex_unlock(&w->lock);
        return w->err;
    }
    uint8_t *p = w->buf + w->used;
    st32(p, (uint32_t)ev->ts_sec, be);
    st32(p + 4, w->nsec ? (uint32_t)ev->ts_usec * 1000u : (uint32_t)ev->ts_usec, be);
    st32(p + 8, incl, be);
    st32(p + 12, (uint32_t)full, be);
    uint8_t hdr[CAP_USBMON_HDR_LEN + ISODESC_LEN * CAP_MAX_ISO_PER_RECORD];
    uint8_t *h = hdr;
    memset(h, 0, CAP_USBMON_HDR_LEN);
    st64(h, ev->urb_id, be);
    h[8] = (uint8_t)ev->type;
    h[9] = ev->xfer_type;
    h[10] = ev->endpoint;
    h[11] = ev->devnum;
    st16(h + 12, ev->busnum, be);
    int setup = ev->type == 'S' && ev->xfer_type == USB_XFER_CONTROL && ev->has_setup;
    h[14] = setup ? 0 : (ev->type == 'S' && ev->xfer_type == USB_XFER_CONTROL ? 'Z' : '-');
    h[15] = (uint8_t)fdata;
    st64(h + 16, (uint64_t)ev->ts_sec, be);
    st32(h + 24, (uint32_t)ev->ts_usec, be);
    st32(h + 28, (uint32_t)ev->status, be);
    st32(h + 32, ev->length, be);
    st32(h + 36, (uint32_t)(full - CAP_USBMON_HDR_LEN), be);
    if (setup) memcpy(h + 40, ev->setup, 8);
    else if (ev->xfer_type == USB_XFER_ISO) {
        st32(h + 40, (uint32_t)ev->iso_error_count, be);
        st32(h + 44, ev->n_iso, be);
    }
    st32(h + 48, (uint32_t)ev->interval, be);
    st32(h + 52, (uint32_t)ev->start_frame, be);
    st32(h + 56, ev->xfer_flags, be);
    st32(h + 60, ev->n_iso, be);
    for (uint32_t i = 0; i < ev->n_iso; i++) {
        uint8_t *d = h + CAP_USBMON_HDR_LEN + ISODESC_LEN * i;
        st32(d, (uint32_t)ev->iso[i].status, be);
        st32(d + 4, ev->iso[i].offset, be);
        st32(d + 8, ev->iso[i].length, be);
        st32(d + 12, 0, be);
    }
    uint32_t hlen = CAP_USBMON_HDR_LEN + ISODESC_LEN * ev->n_iso;
    if (hlen > incl) hlen = incl;
    memcpy(p + RHDR_LEN, hdr, hlen);
    if (incl > hlen) memcpy(p + RHDR_LEN + hlen, ev->data, incl - hlen);
    w->used += RHDR_LEN + incl;
    w->records++;
    pthread_mutex_unlock(&w->lock);
    return 0;
}

/* Closes the file; commit: renames the temporary file onto the path (refusing to replace one
 * that appeared meanwhile when no_clobber), else removes it. */
static int close_writer(struct cap_writer *w, int commit)
{
    pthread_mutex_lock(&w->lock);
    if (commit) flush_locked(w);
    pthread_mutex_unlock(&w->lock);
    int err = commit ? w->err : 0;
    if (commit && !err && !w->direct && fdatasync(w->fd) != 0) {
        err = -errno;
        LOG_E("capture", "%s: sync failed: %s", w->tmp, strerror(-err));
    }
    if (close(w->fd) != 0 && commit && !err) {
        err = -errno;
        LOG_E("capture", "%s: close failed: %s", w->path, strerror(-err));
    }
    if (!w->direct) {
        if (commit && !err) {
            int rr = w->no_clobber ? renameat2(AT_FDCWD, w->tmp, AT_FDCWD, w->path, RENAME_NOREPLACE)
                                   : rename(w->tmp, w->path);
            if (rr != 0) {
                err = -errno;
                LOG_E("capture", "%s: cannot rename %s onto it: %s", w->path, w->tmp, strerror(-err));
            }
        }
        if (!commit || err) unlink(w->tmp);
    }
    pthread_mutex_destroy(&w->lock);
    free(w->buf);
    free(w);
    return err;
}

int cap_pcap_finish(struct cap_writer *w)
{
    return w ? close_writer(w, 1) : 0;
}

void cap_pcap_discard(struct cap_writer *w)
{
    if (w) close_writer(w, 0);
}

void cap_pcap_tap(void *ctx, const struct usb_event *ev)
{
    cap_pcap_write((struct cap_writer *)ctx, ev);
}
