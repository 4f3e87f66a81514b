/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the usbmon pcap reader (drivers/capture/cap_pcap.c), strict and lenient (the
 * replay shim's mode: resynchronisation after damage). Every decoded record is walked: iso
 * descriptors and data must lie inside the mapping (ASan reports otherwise). */
#include <stdlib.h>
#include "fuzz_common.h"
#include "capture/cap_pcap.h"

static void walk(const char *path, int lenient)
{
    struct cap_reader *r;
    if (cap_pcap_open(path, &r)) return;
    cap_pcap_set_lenient(r, lenient);
    struct usb_event ev;
    volatile uint32_t sum = 0;
    for (int pass = 0; pass < 2; pass++) {
        int n = 0;
        while (cap_pcap_next(r, &ev) == 1 && n++ < 100000) {
            if (ev.data)
                for (uint32_t i = 0; i < ev.data_len; i += 64) sum += ev.data[i];
            if (ev.data && ev.data_len) sum += ev.data[ev.data_len - 1];
            for (uint32_t i = 0; i < ev.n_iso; i++) {
                const struct usb_iso_packet *p = &ev.iso[i];
                sum += (uint32_t)p->status;
                if (ev.data && p->length && (uint64_t)p->offset + p->length <= ev.data_len)
                    sum += ev.data[p->offset] + ev.data[p->offset + p->length - 1];
            }
            sum += (uint32_t)cap_pcap_record_offset(r);
        }
        cap_pcap_rewind(r);
    }
    size_t idx, off, bytes;
    cap_pcap_damage(r, &idx, &off, &bytes);
    cap_pcap_close(r);
    (void)sum;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fz_input_path(data, size);
    if (!path) return 0;
    walk(path, 0);
    walk(path, 1);
    return 0;
}
