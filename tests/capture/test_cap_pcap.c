/* SPDX-License-Identifier: Apache-2.0 */
/* test_cap_pcap.c — the pcap reader and writer: round trips in both byte orders and µs/ns, tshark
 * and capinfos agreeing with what we wrote, damaged and foreign files refused with a message that
 * names the file, the record and the offset, snaplen cuts, several writer threads. */
#include <errno.h>
#include <pthread.h>
#include <sys/stat.h>

#include "../support/test.h"
#include "cap_test_util.h"
#include "capture/cap_pcap.h"
#include "core/bytes.h"

/* ---------------------------------------------------------------- a fixed set of events */
static uint8_t out_data[18] = { 'G', 'M', 5, 0, 0x16, 0, 3, 0, 0x41, 0, 0, 0, 0, 0, 0, 0, 0, 0 };
static uint8_t in_data[16] = { 'R', 'B', 4, 0, 0x16, 0, 3, 0, 0, 0, 1, 0, 2, 0, 3, 0 };
static uint8_t iso_data[1920 + 24];
static struct usb_iso_packet iso_s[2] = { { 0, 0, 1920 }, { 0, 1920, 1920 } };
static struct usb_iso_packet iso_c[2] = { { 0, 0, 1760 }, { -71, 1920, 24 } };

#define N_EV 7
static void make_events(struct usb_event *ev)
{
    for (size_t i = 0; i < sizeof iso_data; i++) iso_data[i] = (uint8_t)(i * 13 + 1);
    memset(ev, 0, sizeof *ev * N_EV);
    static const uint8_t su_out[8] = { 0x40, 0, 0, 0, 0, 0, 18, 0 }, su_in[8] = { 0xC0, 0, 0, 0, 0, 0, 0, 2 };
    ev[0] = (struct usb_event){ .urb_id = 0xffff888100001000ull, .type = 'S', .xfer_type = USB_XFER_CONTROL,
        .endpoint = 0x00, .devnum = 5, .busnum = 1, .status = -115, .length = 18, .has_setup = 1,
        .data = out_data, .data_len = 18, .ts_sec = 1700000000, .ts_usec = 10 };
    memcpy(ev[0].setup, su_out, 8);
    ev[1] = (struct usb_event){ .urb_id = 0xffff888100001000ull, .type = 'C', .xfer_type = USB_XFER_CONTROL,
        .endpoint = 0x00, .devnum = 5, .busnum = 1, .status = 0, .length = 18, .ts_sec = 1700000000, .ts_usec = 60 };
    ev[2] = (struct usb_event){ .urb_id = 0xffff888100002000ull, .type = 'S', .xfer_type = USB_XFER_CONTROL,
        .endpoint = 0x80, .devnum = 5, .busnum = 1, .status = -115, .length = 512, .has_setup = 1,
        .xfer_flags = 0x200, .ts_sec = 1700000000, .ts_usec = 100 };
    memcpy(ev[2].setup, su_in, 8);
    ev[3] = (struct usb_event){ .urb_id = 0xffff888100002000ull, .type = 'C', .xfer_type = USB_XFER_CONTROL,
        .endpoint = 0x80, .devnum = 5, .busnum = 1, .status = 0, .length = 16, .data = in_data, .data_len = 16,
        .xfer_flags = 0x200, .ts_sec = 1700000000, .ts_usec = 170 };
    ev[4] = (struct usb_event){ .urb_id = 0xffff888100003000ull, .type = 'S', .xfer_type = USB_XFER_ISO,
        .endpoint = 0x82, .devnum = 5, .busnum = 1, .status = -115, .length = 3840, .n_iso = 2, .iso = iso_s,
        .interval = 1, .xfer_flags = 0x202, .ts_sec = 1700000000, .ts_usec = 999999 };
    ev[5] = (struct usb_event){ .urb_id = 0xffff888100003000ull, .type = 'C', .xfer_type = USB_XFER_ISO,
        .endpoint = 0x82, .devnum = 5, .busnum = 1, .status = 0, .length = 1784, .n_iso = 2, .iso = iso_c,
        .iso_error_count = 1, .data = iso_data, .data_len = sizeof iso_data, .interval = 1, .start_frame = 4242,
        .xfer_flags = 0x202, .ts_sec = 1700000001, .ts_usec = 2000 };
    ev[6] = (struct usb_event){ .urb_id = 0xffff888100004000ull, .type = 'E', .xfer_type = USB_XFER_BULK,
        .endpoint = 0x01, .devnum = 4, .busnum = 1, .status = -19, .length = 20, .ts_sec = 1700000001, .ts_usec = 3000 };
}

static int write_events(const char *path, unsigned flags, uint32_t snaplen)
{
    struct usb_event ev[N_EV];
    make_events(ev);
    struct cap_writer *w;
    int rc = cap_pcap_create_ex(path, snaplen, flags, &w);
    if (rc) return rc;
    for (int i = 0; i < N_EV; i++)
        if ((rc = cap_pcap_write(w, &ev[i]))) break;
    int rc2 = cap_pcap_finish(w);
    return rc ? rc : rc2;
}

static void check_same(const struct usb_event *a, const struct usb_event *b, int i)
{
    CHECK_EQ_INT(a->urb_id == b->urb_id, 1);
    CHECK_EQ_INT(a->type, b->type);
    CHECK_EQ_INT(a->xfer_type, b->xfer_type);
    CHECK_EQ_INT(a->endpoint, b->endpoint);
    CHECK_EQ_INT(a->devnum, b->devnum);
    CHECK_EQ_INT(a->busnum, b->busnum);
    CHECK_EQ_INT(a->status, b->status);
    CHECK_EQ_INT(a->length, b->length);
    CHECK_EQ_INT(a->has_setup, b->has_setup);
    if (a->has_setup) CHECK(!memcmp(a->setup, b->setup, 8));
    CHECK_EQ_INT(a->data_len, b->data_len);
    if (a->data_len && b->data) CHECK(!memcmp(a->data, b->data, a->data_len));
    CHECK_EQ_INT(a->n_iso, b->n_iso);
    for (uint32_t k = 0; k < a->n_iso && b->iso; k++) {
        CHECK_EQ_INT(a->iso[k].status, b->iso[k].status);
        CHECK_EQ_INT(a->iso[k].offset, b->iso[k].offset);
        CHECK_EQ_INT(a->iso[k].length, b->iso[k].length);
    }
    CHECK_EQ_INT(a->iso_error_count, b->iso_error_count);
    CHECK_EQ_INT(a->interval, b->interval);
    CHECK_EQ_INT(a->start_frame, b->start_frame);
    CHECK_EQ_INT(a->xfer_flags, b->xfer_flags);
    CHECK_EQ_INT(a->ts_sec, b->ts_sec);
    CHECK_EQ_INT(a->ts_usec, b->ts_usec);
    if (t_case_failed) NOTE("event %d differs", i);
}

static void round_trip(unsigned flags)
{
    const char *p = t_path("rt.pcap");
    CHECK_EQ_INT(write_events(p, flags, 0), 0);
    struct cap_reader *r;
    CHECK_EQ_INT(cap_pcap_open(p, &r), 0);
    if (!r) return;
    CHECK_EQ_INT(cap_pcap_is_swapped(r), (flags & CAP_PCAP_BIG_ENDIAN) != 0);
    CHECK_EQ_INT(cap_pcap_is_nsec(r), (flags & CAP_PCAP_NSEC) != 0);
    CHECK_EQ_INT(cap_pcap_snaplen(r), 0x40000);
    struct usb_event want[N_EV], got;
    make_events(want);
    for (int i = 0; i < N_EV; i++) {
        CHECK_EQ_INT(cap_pcap_next(r, &got), 1);
        check_same(&want[i], &got, i);
        CHECK_EQ_INT(cap_pcap_record_index(r), i);
    }
    CHECK_EQ_INT(cap_pcap_next(r, &got), 0);
    cap_pcap_rewind(r);
    CHECK_EQ_INT(cap_pcap_next(r, &got), 1);
    CHECK_EQ_INT(cap_pcap_record_offset(r), 24);
    CHECK(got.urb_id == want[0].urb_id);
    cap_pcap_close(r);
}

TEST(round_trip_le_usec) { round_trip(0); }
TEST(round_trip_be_usec) { round_trip(CAP_PCAP_BIG_ENDIAN); }
TEST(round_trip_le_nsec) { round_trip(CAP_PCAP_NSEC); }
TEST(round_trip_be_nsec) { round_trip(CAP_PCAP_BIG_ENDIAN | CAP_PCAP_NSEC); }

TEST(iso_record_layout_matches_usbmon)
{ /* byte-level: offsets 36 (len_cap), 44 (numdesc), 60 (ndesc), descriptors, data flag */
    const char *p = t_path("layout.pcap");
    CHECK_EQ_INT(write_events(p, 0, 0), 0);
    FILE *f = fopen(p, "rb");
    static uint8_t b[8192];
    size_t n = fread(b, 1, sizeof b, f);
    fclose(f);
    CHECK(n > 24);
    CHECK(b[0] == 0xd4 && b[1] == 0xc3 && b[2] == 0xb2 && b[3] == 0xa1 && b[20] == 220);
    size_t off = 24;
    for (int i = 0; i < 5; i++) off += 16 + (b[off + 8] | b[off + 9] << 8 | b[off + 10] << 16);
    const uint8_t *h = b + off + 16; /* record 5: the iso completion */
    CHECK_EQ_INT(h[8], 'C');
    CHECK_EQ_INT(h[9], 0);
    CHECK_EQ_INT(h[10], 0x82);
    CHECK_EQ_INT(h[14], '-');
    CHECK_EQ_INT(h[15], 0);
    CHECK_EQ_INT(h[36] | h[37] << 8, 32 + 1944);
    CHECK_EQ_INT(h[40], 1);  /* error_count */
    CHECK_EQ_INT(h[44], 2);  /* numdesc */
    CHECK_EQ_INT(h[60], 2);  /* ndesc */
    CHECK_EQ_INT(h[64 + 16 + 4] | h[64 + 16 + 5] << 8, 1920); /* second descriptor offset */
    CHECK_EQ_INT((int8_t)h[64 + 16], -71);
    const uint8_t *s = b + 24 + 16; /* record 0: control S */
    CHECK_EQ_INT(s[14], 0);
    CHECK_EQ_INT(s[40], 0x40);
    CHECK_EQ_INT(s[46], 18);
    const uint8_t *c = b + 24 + 16 + 64 + 18 + 16; /* record 1: OUT completion, '>' */
    CHECK_EQ_INT(c[15], '>');
}

TEST(tshark_decodes_what_we_wrote)
{
    if (!t_have("tshark")) SKIP("tshark not installed");
    for (int be = 0; be < 2; be++) {
        const char *p = t_path(be ? "ts_be.pcap" : "ts.pcap");
        CHECK_EQ_INT(write_events(p, be ? CAP_PCAP_BIG_ENDIAN : 0, 0), 0);
        char cmd[512];
        snprintf(cmd, sizeof cmd, "tshark -r '%s' -T fields -e usb.urb_type -e usb.transfer_type "
                 "-e usb.endpoint_address -e usb.device_address -e usb.urb_status -e usb.setup.bRequest "
                 "-e usb.setup.wLength -e usb.iso.iso_len -e usb.iso.iso_off -e usb.iso.iso_status 2>/dev/null", p);
        char *out = t_shell(cmd, NULL);
        CHECK(out != NULL);
        if (!out) return;
        const char *want =
            "'S'\t0x02\t0x00\t5\t-115\t0\t18\t\t\t\n"
            "'C'\t0x02\t0x00\t5\t0\t\t\t\t\t\n"
            "'S'\t0x02\t0x80\t5\t-115\t0\t512\t\t\t\n"
            "'C'\t0x02\t0x80\t5\t0\t\t\t\t\t\n"
            "'S'\t0x00\t0x82\t5\t-115\t\t\t1920,1920\t0,1920\t0,0\n"
            "'C'\t0x00\t0x82\t5\t0\t\t\t1760,24\t0,1920\t0,-71\n"
            "'E'\t0x03\t0x01\t4\t-19\t\t\t\t\t\n";
        CHECK(!strcmp(out, want));
        if (strcmp(out, want)) NOTE("tshark printed:\n%s", out);
    }
}

TEST(capinfos_agrees_on_record_count)
{
    if (!t_have("capinfos")) SKIP("capinfos not installed");
    const char *p = t_path("ci.pcap");
    CHECK_EQ_INT(write_events(p, 0, 0), 0);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "capinfos -c -M '%s' 2>/dev/null", p);
    char *out = t_shell(cmd, NULL);
    CHECK(out && strstr(out, "Number of packets:   7"));
}

TEST(files_rewritten_by_editcap_read_back_equal)
{ /* an independent writer: editcap's classic pcap and nanosecond pcap, and back from pcapng */
    if (!t_have("editcap")) SKIP("editcap not installed");
    const char *ours = t_path("e_ours.pcap");
    CHECK_EQ_INT(write_events(ours, 0, 0), 0);
    static const char *const fmts[] = { "pcap", "nsecpcap" };
    for (int k = 0; k < 2; k++) {
        const char *out = t_path("e_out.pcap");
        char cmd[600];
        snprintf(cmd, sizeof cmd, "editcap -F %s '%s' '%s' 2>/dev/null", fmts[k], ours, out);
        CHECK_EQ_INT(system(cmd), 0);
        struct cap_reader *r;
        CHECK_EQ_INT(cap_pcap_open(out, &r), 0);
        if (!r) continue;
        CHECK_EQ_INT(cap_pcap_is_nsec(r), k == 1);
        struct usb_event want[N_EV], got;
        make_events(want);
        int n = 0;
        while (cap_pcap_next(r, &got) == 1 && n < N_EV) { check_same(&want[n], &got, n); n++; }
        CHECK_EQ_INT(n, N_EV);
        cap_pcap_close(r);
    }
}

static void expect_error(const char *path, int at_open, const char *needle)
{
    t_log[0] = 0;
    struct cap_reader *r = NULL;
    int rc = cap_pcap_open(path, &r);
    if (at_open) {
        CHECK_EQ_INT(rc, -EINVAL);
        CHECK(r == NULL);
    } else {
        CHECK_EQ_INT(rc, 0);
        struct usb_event ev;
        int k = 0;
        while (r && (rc = cap_pcap_next(r, &ev)) == 1) k++;
        CHECK_EQ_INT(rc, -EINVAL);
        CHECK_EQ_INT(cap_pcap_next(r, &ev), 0); /* stops after a damaged record */
        cap_pcap_close(r);
    }
    CHECK(strstr(t_log, path) != NULL);
    CHECK(strstr(t_log, needle) != NULL);
    if (!strstr(t_log, needle)) NOTE("log was: %s (wanted %s)", t_log, needle);
}

static long file_size(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 ? (long)st.st_size : -1;
}

TEST(truncated_files_name_record_and_offset)
{
    const char *p = t_path("full.pcap"), *q = t_path("cut.pcap");
    CHECK_EQ_INT(write_events(p, 0, 0), 0);
    long n = file_size(p);
    /* record offsets: 24, 24+16+82=122, 122+80=202 ... */
    struct { long cut; const char *needle; } cases[] = {
        { 24 + 10, "record 0 at offset 24: truncated record header: 10 of 16 bytes" },
        { 24 + 16 + 40, "record 0 at offset 24: truncated record: incl_len 82 but only 40 bytes left" },
        { 122 + 16 + 3, "record 1 at offset 122: truncated record: incl_len 64 but only 3 bytes left" },
        { n - 1, "record 6 at offset" },
    };
    for (size_t i = 0; i < AVB_COUNTOF(cases); i++) {
        char cmd[400];
        snprintf(cmd, sizeof cmd, "head -c %ld '%s' > '%s'", cases[i].cut, p, q);
        CHECK_EQ_INT(system(cmd), 0);
        expect_error(q, 0, cases[i].needle);
    }
    FILE *f = fopen(q, "wb");
    fwrite("\xd4\xc3\xb2\xa1\x02\x00", 1, 6, f);
    fclose(f);
    expect_error(q, 1, "header at offset 0: file is 6 bytes");
}

static void write_header(const char *path, uint32_t magic, uint32_t link)
{
    uint8_t g[24] = { 0 };
    memcpy(g, &magic, 4);
    g[4] = 2; g[6] = 4;
    g[16] = 0; g[17] = 0; g[18] = 4; /* snaplen 0x40000 */
    memcpy(g + 20, &link, 4);
    FILE *f = fopen(path, "wb");
    fwrite(g, 1, sizeof g, f);
    static const uint8_t pad[64] = { 0 };
    fwrite(pad, 1, sizeof pad, f);
    fclose(f);
}

TEST(foreign_files_are_refused_clearly)
{
    const char *p = t_path("foreign.pcap");
    write_header(p, 0xA1B2C3D4u, 189);
    expect_error(p, 1, "link type 189 (LINKTYPE_USB_LINUX, 48-byte header)");
    write_header(p, 0xA1B2C3D4u, 1);
    expect_error(p, 1, "link type 1 is not usbmon");
    write_header(p, 0x0A0D0D0Au, 0);
    expect_error(p, 1, "pcapng file");
    write_header(p, 0x12345678u, 220);
    expect_error(p, 1, "bad magic 0x12345678");
    if (t_have("editcap")) { /* a real pcapng made by editcap from our own file */
        const char *ours = t_path("ours.pcap"), *ng = t_path("ours.pcapng");
        CHECK_EQ_INT(write_events(ours, 0, 0), 0);
        char cmd[400];
        snprintf(cmd, sizeof cmd, "editcap -F pcapng '%s' '%s' 2>/dev/null", ours, ng);
        CHECK_EQ_INT(system(cmd), 0);
        expect_error(ng, 1, "pcapng file");
    }
    t_log[0] = 0;
    struct cap_reader *r;
    CHECK_EQ_INT(cap_pcap_open(t_path("does-not-exist.pcap"), &r), -ENOENT);
    CHECK(strstr(t_log, "does-not-exist.pcap") != NULL);
}

/* Patches one byte (or a LE u32) of record 5 (the iso C) and expects the reader to refuse it. */
static void patch_and_expect(size_t rel, uint32_t value, int width, const char *needle)
{
    const char *p = t_path("patch.pcap");
    CHECK_EQ_INT(write_events(p, 0, 0), 0);
    FILE *f = fopen(p, "r+b");
    uint8_t b[4096];
    size_t n = fread(b, 1, sizeof b, f);
    size_t off = 24;
    for (int i = 0; i < 5 && off < n; i++) off += 16 + (b[off + 8] | b[off + 9] << 8 | b[off + 10] << 16);
    fseek(f, (long)(off + rel), SEEK_SET);
    fwrite(&value, 1, (size_t)width, f);
    fclose(f);
    char want[200];
    snprintf(want, sizeof want, "record 5 at offset %zu: %s", off, needle);
    expect_error(p, 0, want);
}

TEST(damaged_fields_are_refused)
{
    patch_and_expect(16 + 60, 200, 4, "ndesc 200 exceeds the kernel limit 128");
    patch_and_expect(16 + 60, 127, 4, "ndesc 127 needs 2032 descriptor bytes, record has 1976");
    patch_and_expect(16 + 36, 5, 4, "usbmon len_cap 5 but");
    patch_and_expect(16 + 8, 'X', 1, "unknown usbmon event type 0x58");
    patch_and_expect(16 + 9, 7, 1, "unknown transfer type 7");
    patch_and_expect(16 + 64 + 16 + 8, 5000, 4, "iso descriptor 1: offset 1920 + length 5000 beyond the 1944 data bytes");
    patch_and_expect(8, 40, 4, "incl_len 40 shorter than the 64-byte usbmon header");
}

TEST(ring_filler_records_are_skipped)
{
    const char *p = t_path("filler.pcap");
    CHECK_EQ_INT(write_events(p, 0, 0), 0);
    FILE *f = fopen(p, "r+b");
    fseek(f, 24 + 16 + 8, SEEK_SET); /* record 0's type byte */
    fputc('@', f);
    fclose(f);
    struct cap_reader *r;
    CHECK_EQ_INT(cap_pcap_open(p, &r), 0);
    struct usb_event ev;
    CHECK_EQ_INT(cap_pcap_next(r, &ev), 1);
    CHECK_EQ_INT(cap_pcap_record_index(r), 1);
    CHECK_EQ_INT(ev.type, 'C');
    int k = 1;
    while (cap_pcap_next(r, &ev) == 1) k++;
    CHECK_EQ_INT(k, 6);
    cap_pcap_close(r);
}

TEST(snaplen_cuts_records_and_reader_accepts_them)
{
    const char *p = t_path("snap.pcap");
    CHECK_EQ_INT(write_events(p, 0, 200), 0);
    struct cap_reader *r;
    CHECK_EQ_INT(cap_pcap_open(p, &r), 0);
    struct usb_event ev;
    int k = 0, cut = 0;
    while (cap_pcap_next(r, &ev) == 1) {
        if (k == 5) {
            CHECK_EQ_INT(ev.n_iso, 2);
            CHECK_EQ_INT(ev.data_len, 200 - 64 - 32);
            CHECK(ev.data && !memcmp(ev.data, iso_data, ev.data_len));
            CHECK_EQ_INT(ev.iso[1].length, 24);
            cut = 1;
        }
        k++;
    }
    CHECK_EQ_INT(k, 7);
    CHECK(cut);
    cap_pcap_close(r);
    if (t_have("tshark")) {
        char cmd[300];
        snprintf(cmd, sizeof cmd, "tshark -r '%s' -T fields -e frame.cap_len -e frame.len 2>/dev/null | sed -n 6p", p);
        char *out = t_shell(cmd, NULL);
        CHECK(out && !strcmp(out, "200\t2040\n"));
    }
}

TEST(reader_survives_random_corruption)
{ /* every length is checked: corrupted files give records or -EINVAL, never a crash */
    const char *p = t_path("fz.pcap"), *q = t_path("fz2.pcap");
    CHECK_EQ_INT(write_events(p, 0, 0), 0);
    FILE *f = fopen(p, "rb");
    static uint8_t orig[8192], b[8192];
    size_t n = fread(orig, 1, sizeof orig, f);
    fclose(f);
    uint32_t seed = 99;
    int opened = 0, damaged = 0, clean = 0;
    for (int it = 0; it < 400; it++) {
        memcpy(b, orig, n);
        size_t len = n;
        for (int k = 0; k < 3; k++) {
            seed = seed * 1103515245u + 12345u;
            size_t at = (seed >> 8) % n;
            seed = seed * 1103515245u + 12345u;
            b[at] = (uint8_t)(seed >> 16);
        }
        if (it % 4 == 0) { seed = seed * 1103515245u + 12345u; len = (seed >> 8) % n; }
        f = fopen(q, "wb");
        fwrite(b, 1, len, f);
        fclose(f);
        struct cap_reader *r;
        if (cap_pcap_open(q, &r) != 0) continue;
        opened++;
        struct usb_event ev;
        int rc, k = 0;
        uint64_t sum = 0;
        while ((rc = cap_pcap_next(r, &ev)) == 1 && k < 100) {
            for (uint32_t i = 0; i < ev.data_len; i++) sum += ev.data[i]; /* touch every byte it claims */
            for (uint32_t i = 0; i < ev.n_iso; i++) sum += ev.iso[i].length;
            k++;
        }
        (void)sum;
        if (rc < 0) damaged++;
        else clean++;
        cap_pcap_close(r);
    }
    CHECK(opened > 300);
    CHECK(damaged > 50);
    NOTE("%d opened, %d with a damaged record, %d read to the end", opened, damaged, clean);
}

/* Window mode gives the same records as the whole mapping, with data at cap_pcap_data_offset, on
 * records larger than the window too, and on a damaged file read leniently (resynchronising). */
static void window_matches_whole(const char *p, size_t win, int lenient, int with_iso)
{
    struct cap_reader *a, *b;
    CHECK_EQ_INT(cap_pcap_open(p, &a), 0);
    CHECK_EQ_INT(cap_pcap_open(p, &b), 0);
    if (!a || !b) return;
    cap_pcap_set_lenient(a, lenient);
    cap_pcap_set_lenient(b, lenient);
    CHECK_EQ_INT(cap_pcap_set_window(b, win), 0);
    cap_pcap_set_iso_data(b, with_iso);
    FILE *f = fopen(p, "rb");
    struct usb_event ea, eb;
    int ra, rb, n = 0, bad = 0;
    static uint8_t file_bytes[4096];
    while ((ra = cap_pcap_next(a, &ea)) == 1) {
        rb = cap_pcap_next(b, &eb);
        CHECK_EQ_INT(rb, 1);
        if (rb != 1) break;
        if (!with_iso && eb.xfer_type == USB_XFER_ISO) { /* payload not read: the rest as recorded */
            CHECK(eb.data == NULL);
            eb.data = ea.data;
        }
        check_same(&ea, &eb, n);
        CHECK_EQ_INT(cap_pcap_record_offset(a), cap_pcap_record_offset(b));
        CHECK_EQ_INT(cap_pcap_data_offset(a), cap_pcap_data_offset(b));
        if (eb.data_len && eb.data_len <= sizeof file_bytes && f) { /* the bytes at the offset are the data */
            fseek(f, (long)cap_pcap_data_offset(b), SEEK_SET);
            bad += fread(file_bytes, 1, eb.data_len, f) != eb.data_len || memcmp(file_bytes, eb.data, eb.data_len);
        }
        n++;
    }
    CHECK_EQ_INT(cap_pcap_next(b, &eb), ra);
    CHECK_EQ_INT(bad, 0);
    CHECK(n > 10);
    if (f) fclose(f);
    NOTE("%d records, window %zu bytes%s%s", n, win, lenient ? ", damaged file, lenient" : "",
         with_iso ? "" : ", iso payloads not read");
    cap_pcap_close(a);
    cap_pcap_close(b);
}

TEST(window_mode_reads_what_the_whole_mapping_reads)
{
    const char *p = t_path("win.pcap");
    struct cap_writer *w;
    CHECK_EQ_INT(cap_pcap_create(p, 0, &w), 0);
    if (!w) return;
    static uint8_t data[20000];
    static const struct usb_iso_packet d[1] = { { 0, 0, 8 } };
    for (int i = 0; i < 600; i++) { /* records of 8 bytes up to 20 kB: larger than a 4 kB window */
        uint32_t len = i % 50 == 7 ? 20000 : 8 + (uint32_t)(i * 37 % 1900);
        for (uint32_t k = 0; k < len; k++) data[k] = (uint8_t)(i + k * 7);
        struct usb_event ev = { .urb_id = (uint64_t)i, .type = 'C', .xfer_type = USB_XFER_ISO, .endpoint = 0x81,
                                .devnum = 5, .busnum = 1, .length = len, .data = data, .data_len = len,
                                .n_iso = 1, .iso = d, .ts_sec = 1, .ts_usec = i };
        CHECK_EQ_INT(cap_pcap_write(w, &ev), 0);
    }
    CHECK_EQ_INT(cap_pcap_finish(w), 0);
    window_matches_whole(p, 4096, 0, 1);
    window_matches_whole(p, 65536, 0, 1);
    window_matches_whole(p, 4096, 0, 0);
    FILE *f = fopen(p, "r+b"); /* damage a record header in the middle: both resynchronise alike */
    if (f) { fseek(f, 200000, SEEK_SET); fwrite("\xff\xff\xff\xff\xff\xff\xff\xff", 1, 8, f); fclose(f); }
    window_matches_whole(p, 4096, 1, 1);
    window_matches_whole(p, 4096, 1, 0);
}

#define THREADS 4
#define PER_THREAD 2000
struct thr { struct cap_writer *w; int k; };
static void *writer_thread(void *arg)
{
    struct thr *t = arg;
    static const struct usb_iso_packet d[1] = { { 0, 0, 8 } };
    uint8_t data[8];
    for (int i = 0; i < PER_THREAD; i++) {
        memcpy(data, &i, sizeof i);
        memcpy(data + 4, &t->k, sizeof t->k);
        struct usb_event ev = { .urb_id = (uint64_t)t->k << 32 | (uint32_t)i, .type = 'C', .xfer_type = USB_XFER_ISO,
                                .endpoint = 0x81, .devnum = 5, .busnum = 1, .length = 8, .data = data, .data_len = 8,
                                .n_iso = 1, .iso = d, .ts_sec = 1, .ts_usec = i };
        cap_pcap_tap(t->w, &ev);
    }
    return NULL;
}

TEST(tap_from_several_threads_keeps_every_record_whole)
{
    const char *p = t_path("thr.pcap");
    struct cap_writer *w;
    CHECK_EQ_INT(cap_pcap_create(p, 0, &w), 0);
    pthread_t th[THREADS];
    struct thr a[THREADS];
    for (int k = 0; k < THREADS; k++) {
        a[k] = (struct thr){ w, k };
        pthread_create(&th[k], NULL, writer_thread, &a[k]);
    }
    for (int k = 0; k < THREADS; k++) pthread_join(th[k], NULL);
    CHECK_EQ_INT(cap_pcap_written(w), THREADS * PER_THREAD);
    CHECK_EQ_INT(cap_pcap_finish(w), 0);
    struct cap_reader *r;
    CHECK_EQ_INT(cap_pcap_open(p, &r), 0);
    struct usb_event ev;
    int next[THREADS] = { 0 }, n = 0, bad = 0;
    while (cap_pcap_next(r, &ev) == 1) {
        int i, k;
        memcpy(&i, ev.data, 4);
        memcpy(&k, ev.data + 4, 4);
        if (k < 0 || k >= THREADS || i != next[k] || ev.urb_id != ((uint64_t)k << 32 | (uint32_t)i)) bad++;
        else next[k]++;
        n++;
    }
    CHECK_EQ_INT(n, THREADS * PER_THREAD);
    CHECK_EQ_INT(bad, 0);
    cap_pcap_close(r);
}

TEST(write_errors_are_reported)
{
    struct cap_writer *w;
    t_log[0] = 0;
    CHECK_EQ_INT(cap_pcap_create("/nonexistent-dir/x.pcap", 0, &w), -ENOENT);
    CHECK(strstr(t_log, "/nonexistent-dir/x.pcap") != NULL);
    if (access("/dev/full", W_OK) != 0) SKIP("/dev/full missing");
    CHECK_EQ_INT(cap_pcap_create("/dev/full", 0, &w), 0);
    struct usb_event ev[N_EV];
    make_events(ev);
    int rc = 0;
    for (int i = 0; i < 2000 && !rc; i++) rc = cap_pcap_write(w, &ev[5]);
    CHECK_EQ_INT(rc, -ENOSPC);
    CHECK_EQ_INT(cap_pcap_finish(w), -ENOSPC);
}

int main(void)
{
    t_setup();
    RUN(round_trip_le_usec);
    RUN(round_trip_be_usec);
    RUN(round_trip_le_nsec);
    RUN(round_trip_be_nsec);
    RUN(iso_record_layout_matches_usbmon);
    RUN(tshark_decodes_what_we_wrote);
    RUN(capinfos_agrees_on_record_count);
    RUN(files_rewritten_by_editcap_read_back_equal);
    RUN(truncated_files_name_record_and_offset);
    RUN(foreign_files_are_refused_clearly);
    RUN(damaged_fields_are_refused);
    RUN(ring_filler_records_are_skipped);
    RUN(snaplen_cuts_records_and_reader_accepts_them);
    RUN(reader_survives_random_corruption);
    RUN(window_mode_reads_what_the_whole_mapping_reads);
    RUN(tap_from_several_threads_keeps_every_record_whole);
    RUN(write_errors_are_reported);
    t_teardown();
    return test_summary();
}
