/* SPDX-License-Identifier: Apache-2.0 */
/* hog_convert — build-time converter (host build only, links dlib): dlib's own HOG face detector
 * (get_frontal_face_detector(), the model serialised inside dlib's header) -> our blob
 * (src/detect/hog_blob.h).
 *
 *   hog_convert OUT.bin
 *
 * Writes what the scanner and the object_detector hold: per detector the threshold and the rank-1
 * filter terms exactly as scan_fhog_pyramid::build_fhog_filterbank hands them to the separable
 * filtering (float), the scanner geometry, the pyramid rate, and the overlap test of the
 * non-maximum suppression. The fixed-point filters are the sums of those terms (double), rounded
 * to int16 with one Q format (w_frac) for all detectors. Checks every value it writes (finite,
 * in range) and names the field it refuses. */
#include <dlib/image_processing/frontal_face_detector.h>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>
extern "C" {
#include "detect/hog_blob.h"
}

namespace {

struct out_buf {
    std::vector<uint8_t> b;
    void u32(uint32_t v) { uint8_t t[4]; hog_wr32(t, v); b.insert(b.end(), t, t + 4); }
    void f32(float f) { uint32_t u; memcpy(&u, &f, 4); u32(u); }
    void f64(double d) { uint64_t u; memcpy(&u, &d, 8); u32((uint32_t)u); u32((uint32_t)(u >> 32)); }
    void i16(int v) { b.push_back((uint8_t)(v & 0xff)); b.push_back((uint8_t)((v >> 8) & 0xff)); }
};

int refuse(const char *field, const char *why)
{
    fprintf(stderr, "hog_convert: dlib frontal_face_detector: field %s: %s\n", field, why);
    return 1;
}

} // namespace

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: hog_convert OUT.bin\n");
        return 2;
    }
    typedef dlib::scan_fhog_pyramid<dlib::pyramid_down<6>> scanner_t;
    dlib::frontal_face_detector det = dlib::get_frontal_face_detector();
    const scanner_t &sc = det.get_scanner();
    const unsigned long nf = det.num_detectors();
    const long rows = (long)sc.get_fhog_window_height(), cols = (long)sc.get_fhog_window_width();
    const long dims = sc.get_num_dimensions();
    if (nf < 1 || nf > HOG_MAX_FILTERS) return refuse("num_detectors", "outside 1..16");
    if (rows < 1 || cols < 1 || rows > HOG_MAX_FILT || cols > HOG_MAX_FILT)
        return refuse("fhog window", "filter rows/cols outside 1..32");
    if (sc.get_feature_extractor().get_num_planes() != HOG_PLANES || dims != rows * cols * HOG_PLANES)
        return refuse("feature extractor", "not 31 fHOG planes");
    if (sc.get_cell_size() != 8) return refuse("cell_size", "not 8 (the fixed path's bilinear weights need 8)");

    std::vector<std::vector<double>> full(nf, std::vector<double>((size_t)rows * cols * HOG_PLANES_PAD, 0.0));
    std::vector<scanner_t::fhog_filterbank> fbs(nf);
    uint32_t n_terms = 0;
    for (unsigned long i = 0; i < nf; i++) {
        fbs[i] = sc.build_fhog_filterbank(det.get_w(i));
        const auto &fb = fbs[i];
        for (int p = 0; p < HOG_PLANES; p++)
            for (size_t j = 0; j < fb.row_filters[p].size(); j++) {
                const auto &rf = fb.row_filters[p][j];
                const auto &cf = fb.col_filters[p][j];
                if (rf.size() != cols || cf.size() != rows) return refuse("row/col filter", "length is not the window's");
                for (long y = 0; y < rows; y++)
                    for (long x = 0; x < cols; x++) {
                        if (!std::isfinite(cf(y)) || !std::isfinite(rf(x))) return refuse("row/col filter", "not finite");
                        full[i][((size_t)y * cols + x) * HOG_PLANES_PAD + p] += (double)cf(y) * (double)rf(x);
                    }
                n_terms++;
            }
    }
    /* Q of the fixed filters: the largest w_frac with max |w| * 2^w_frac <= 32767 and a worst-case
     * window score (L1 * max feature 0.75 * 2^14 * 2^w_frac) below 2^31. */
    double maxw = 0, maxl1 = 0;
    for (unsigned long i = 0; i < nf; i++) {
        double l1 = 0;
        for (double v : full[i]) { maxw = std::max(maxw, std::fabs(v)); l1 += std::fabs(v); }
        maxl1 = std::max(maxl1, l1);
    }
    int w_frac = 15;
    while (w_frac > 0 && (maxw * std::ldexp(1.0, w_frac) > 32767.0 ||
                          maxl1 * 0.75 * std::ldexp(1.0, HOG_FEAT_FRAC + w_frac) >= 2147483648.0))
        w_frac--;
    const dlib::test_box_overlap ov = det.get_overlap_tester();
    if (!(ov.get_iou_thresh() >= 0 && ov.get_iou_thresh() <= 1 && ov.get_percent_covered_thresh() >= 0 &&
          ov.get_percent_covered_thresh() <= 1))
        return refuse("overlap tester", "thresholds outside 0..1");

    out_buf pl;
    pl.f64(ov.get_iou_thresh());
    pl.f64(ov.get_percent_covered_thresh());
    for (unsigned long i = 0; i < nf; i++) {
        double thr = det.get_w(i)(dims);
        if (!std::isfinite(thr)) return refuse("w(dims) (threshold)", "not finite");
        pl.f64(thr);
        pl.u32((uint32_t)fbs[i].num_separable_filters());
        pl.u32(0);
    }
    for (unsigned long i = 0; i < nf; i++)
        for (int p = 0; p < HOG_PLANES; p++)
            for (size_t j = 0; j < fbs[i].row_filters[p].size(); j++) {
                pl.u32((uint32_t)p);
                for (long y = 0; y < rows; y++) pl.f32(fbs[i].col_filters[p][j](y));
                for (long x = 0; x < cols; x++) pl.f32(fbs[i].row_filters[p][j](x));
            }
    for (unsigned long i = 0; i < nf; i++)
        for (double v : full[i]) pl.i16((int)std::lround(v * std::ldexp(1.0, w_frac)));

    uint8_t hdr[HOG_BLOB_HDR_BYTES] = {0};
    uint32_t h[HOG_H_WORDS] = {0};
    h[HOG_H_MAGIC] = HOG_BLOB_MAGIC;
    h[HOG_H_VERSION] = HOG_BLOB_VERSION;
    h[HOG_H_HDR_BYTES] = HOG_BLOB_HDR_BYTES;
    h[HOG_H_FILTERS] = (uint32_t)nf;
    h[HOG_H_PLANES] = HOG_PLANES;
    h[HOG_H_FILT_ROWS] = (uint32_t)rows;
    h[HOG_H_FILT_COLS] = (uint32_t)cols;
    h[HOG_H_CELL] = (uint32_t)sc.get_cell_size();
    h[HOG_H_PADDING] = (uint32_t)sc.get_padding();
    h[HOG_H_WIN_W] = (uint32_t)sc.get_detection_window_width();
    h[HOG_H_WIN_H] = (uint32_t)sc.get_detection_window_height();
    h[HOG_H_PYR_N] = 6;
    h[HOG_H_MIN_LAYER_W] = (uint32_t)sc.get_min_pyramid_layer_width();
    h[HOG_H_MIN_LAYER_H] = (uint32_t)sc.get_min_pyramid_layer_height();
    h[HOG_H_MAX_LEVELS] = (uint32_t)std::min<unsigned long>(sc.get_max_pyramid_levels(), 0xffffffffu);
    h[HOG_H_TERMS] = n_terms;
    h[HOG_H_W_FRAC] = (uint32_t)w_frac;
    h[HOG_H_PAYLOAD] = (uint32_t)pl.b.size();
    for (int k = 0; k < HOG_H_CRC; k++) hog_wr32(hdr + 4 * k, h[k]);
    uint32_t crc = avb_crc32(0, hdr, 4 * HOG_H_CRC);
    crc = avb_crc32(crc, pl.b.data(), pl.b.size());
    hog_wr32(hdr + 4 * HOG_H_CRC, crc);

    /* OUT.tmp, renamed to OUT: a failed run never leaves a half-written model under its name */
    std::string tmp = std::string(argv[1]) + ".tmp";
    FILE *f = fopen(tmp.c_str(), "wb");
    if (!f) {
        fprintf(stderr, "hog_convert: %s: %s\n", tmp.c_str(), strerror(errno));
        return 1;
    }
    bool ok = fwrite(hdr, 1, sizeof hdr, f) == sizeof hdr && fwrite(pl.b.data(), 1, pl.b.size(), f) == pl.b.size();
    ok = fclose(f) == 0 && ok;
    if (!ok || rename(tmp.c_str(), argv[1]) != 0) {
        fprintf(stderr, "hog_convert: %s: write failed: %s\n", ok ? argv[1] : tmp.c_str(), strerror(errno));
        remove(tmp.c_str());
        return 1;
    }
    fprintf(stderr, "hog_convert: dlib get_frontal_face_detector -> %s (%zu bytes, crc32 %08x): %lu detectors, %ldx%ld cells x 31 planes, %u rank-1 terms, window %lux%lu, cell %d, "
            "padding %lu, pyramid_down<6>, min layer %lux%lu; NMS iou %.6f covered %.6f; fixed w_frac %d "
            "(max |w| %.4f, max L1 %.1f)\n", argv[1], sizeof hdr + pl.b.size(), (unsigned)crc,
            nf, rows, cols, n_terms, sc.get_detection_window_width(), sc.get_detection_window_height(),
            (int)sc.get_cell_size(), sc.get_padding(), sc.get_min_pyramid_layer_width(),
            sc.get_min_pyramid_layer_height(), ov.get_iou_thresh(), ov.get_percent_covered_thresh(), w_frac, maxw,
            maxl1);
    return 0;
}
