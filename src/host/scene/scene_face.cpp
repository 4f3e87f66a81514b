/* SPDX-License-Identifier: Apache-2.0 */
// scene_face.cpp — fit, deformation, pose, rasterisation and warp of the synthetic scene's face
// (scene_face.hpp has the frames, units and the model).
#include "scene_face.hpp"
#include <opencv2/imgproc.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

namespace {
const double PIVOT[3] = { 0.0, 20.0, 90.0 };   // model frame, mm: behind the face, below the centroid
const double FOCAL_PX = 525.0;                 // Kinect v1 RGB focal length at 640x480

void rot_mul(const double a[3][3], const double b[3][3], double out[3][3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) out[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
}

// R = Ry(yaw) Rx(pitch) Rz(roll), right-handed about the camera axes (x right, y down, z forward).
void rot_ypr(double yaw, double pitch, double roll, double r[3][3])
{
    double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch);
    double cr = std::cos(roll), sr = std::sin(roll);
    const double ry[3][3] = { { cy, 0, sy }, { 0, 1, 0 }, { -sy, 0, cy } };
    const double rx[3][3] = { { 1, 0, 0 }, { 0, cp, -sp }, { 0, sp, cp } };
    const double rz[3][3] = { { cr, -sr, 0 }, { sr, cr, 0 }, { 0, 0, 1 } };
    double t[3][3];
    rot_mul(ry, rx, t);
    rot_mul(t, rz, r);
}

double tps_u(double r2) { return r2 > 1e-12 ? 0.5 * r2 * std::log(r2) : 0.0; }   // r^2 log r

// The boundary loops of the triangle mesh (edges used by one triangle), each as a vertex cycle.
std::vector<std::vector<int>> boundary_loops(const std::vector<int> &tri, int nv)
{
    std::map<std::pair<int, int>, int> count;
    for (size_t t = 0; t + 2 < tri.size(); t += 3)
        for (int e = 0; e < 3; e++) {
            int a = tri[t + e], b = tri[t + (e + 1) % 3];
            count[{ std::min(a, b), std::max(a, b) }]++;
        }
    std::vector<std::vector<int>> nb(nv);
    for (const auto &kv : count)
        if (kv.second == 1) { nb[kv.first.first].push_back(kv.first.second); nb[kv.first.second].push_back(kv.first.first); }
    std::vector<char> used(nv, 0);
    std::vector<std::vector<int>> loops;
    for (int s = 0; s < nv; s++) {
        if (used[s] || nb[s].size() != 2) continue;
        std::vector<int> loop;
        int prev = -1, cur = s;
        while (!used[cur]) {
            used[cur] = 1;
            loop.push_back(cur);
            int next = -1;
            for (int n : nb[cur]) if (n != prev && !used[n]) { next = n; break; }
            if (next < 0) break;
            prev = cur;
            cur = next;
        }
        if (loop.size() >= 3) loops.push_back(loop);
    }
    return loops;
}
} // namespace

int sf_fit(sf_face &f, const struct blend_basis *b, const double *lx, const double *ly)
{
    if (b->n_landmarks != 68) { fprintf(stderr, "avb-mkscene: the basis has %d landmarks, not 68\n", b->n_landmarks); return -1; }
    f.basis = b;
    f.nv = b->n_vertices;
    for (int k = 0; k < 68; k++) f.lm[k] = b->landmarks[k];
    std::vector<double> c(3 * f.nv);
    for (int i = 0; i < 3 * f.nv; i++) c[i] = b->neutral_mm_q10[i] / 1024.0 * (i % 3 ? -1.0 : 1.0);
    double mc[3] = { 0, 0, 0 }, mq[2] = { 0, 0 };
    for (int k = 17; k < 68; k++) {
        for (int d = 0; d < 3; d++) mc[d] += c[3 * f.lm[k] + d] / 51.0;
        mq[0] += lx[k] / 51.0; mq[1] += ly[k] / 51.0;
    }
    for (int i = 0; i < f.nv; i++) for (int d = 0; d < 3; d++) c[3 * i + d] -= mc[d];
    // 2D similarity of the inner landmarks (least squares: a = s cos, b = s sin)
    double a = 0, bb = 0, var = 0;
    for (int k = 17; k < 68; k++) {
        double px = c[3 * f.lm[k]], py = c[3 * f.lm[k] + 1], qx = lx[k] - mq[0], qy = ly[k] - mq[1];
        a += px * qx + py * qy; bb += px * qy - py * qx; var += px * px + py * py;
    }
    double sc = std::sqrt(a * a + bb * bb) / var;
    if (!(sc > 0.05 && sc < 20)) { fprintf(stderr, "avb-mkscene: the landmarks do not fit the face mesh (scale %g px/mm)\n", sc); return -1; }
    f.s = sc; f.phi = std::atan2(bb, a); f.z0 = FOCAL_PX / sc; f.tx = mq[0]; f.ty = mq[1];
    const double cs = std::cos(f.phi), sn = std::sin(f.phi);
    // residuals of all 68 points, back in the model plane (mm), and a thin-plate spline through them
    const int n = 68;
    cv::Mat A = cv::Mat::zeros(n + 3, n + 3, CV_64F), rhs = cv::Mat::zeros(n + 3, 2, CV_64F);
    double ss = 0;
    for (int k = 0; k < n; k++) {
        double px = c[3 * f.lm[k]], py = c[3 * f.lm[k] + 1];
        double ux = sc * (cs * px - sn * py) + mq[0], uy = sc * (sn * px + cs * py) + mq[1];
        double ex = (lx[k] - ux) / sc, ey = (ly[k] - uy) / sc;
        if (k >= 17) ss += (ex * ex + ey * ey) * sc * sc;
        rhs.at<double>(k, 0) = cs * ex + sn * ey;          // Rz(-phi)
        rhs.at<double>(k, 1) = -sn * ex + cs * ey;
        for (int j = 0; j < n; j++) {
            double dx = px - c[3 * f.lm[j]], dy = py - c[3 * f.lm[j] + 1];
            A.at<double>(k, j) = tps_u(dx * dx + dy * dy);
        }
        A.at<double>(k, n) = A.at<double>(n, k) = 1;
        A.at<double>(k, n + 1) = A.at<double>(n + 1, k) = px;
        A.at<double>(k, n + 2) = A.at<double>(n + 2, k) = py;
    }
    f.fit_rms_px = std::sqrt(ss / 51.0);
    cv::Mat wts;
    if (!cv::solve(A, rhs, wts, cv::DECOMP_SVD)) { fprintf(stderr, "avb-mkscene: the landmark spline is singular\n"); return -1; }
    double cx[68], cy[68];                              // the controls, before any vertex moves
    for (int j = 0; j < n; j++) { cx[j] = c[3 * f.lm[j]]; cy[j] = c[3 * f.lm[j] + 1]; }
    for (int i = 0; i < f.nv; i++) {
        double px = c[3 * i], py = c[3 * i + 1], d[2];
        for (int o = 0; o < 2; o++) {
            d[o] = wts.at<double>(n, o) + wts.at<double>(n + 1, o) * px + wts.at<double>(n + 2, o) * py;
            for (int j = 0; j < n; j++) {
                double dx = px - cx[j], dy = py - cy[j];
                d[o] += wts.at<double>(j, o) * tps_u(dx * dx + dy * dy);
            }
        }
        c[3 * i] += d[0];
        c[3 * i + 1] += d[1];
    }
    // the eye and mouth openings: boundary loops through the eye (36..47) and inner lip (60..67) points
    f.tri.assign(b->triangles, b->triangles + 3 * b->n_triangles);
    f.kind.assign(b->n_triangles, 0);
    f.holes.clear();
    f.hole_kind.clear();
    for (const std::vector<int> &loop : boundary_loops(f.tri, f.nv)) {
        int k = 0;
        for (int v : loop)
            for (int l = 36; l < 68; l++)
                if (f.lm[l] == v && (l < 48 || l >= 60)) k = l < 48 ? 1 : 2;
        if (!k) continue;
        int centre = f.nv + (int)f.holes.size();
        for (size_t i = 0; i < loop.size(); i++) {
            f.tri.push_back(loop[i]); f.tri.push_back(loop[(i + 1) % loop.size()]); f.tri.push_back(centre);
            f.kind.push_back((unsigned char)k);
        }
        f.holes.push_back(loop);
        f.hole_kind.push_back(k);
    }
    int eyes = (int)std::count(f.hole_kind.begin(), f.hole_kind.end(), 1), mouths = (int)std::count(f.hole_kind.begin(), f.hole_kind.end(), 2);
    if (eyes != 2 || mouths != 1) { fprintf(stderr, "avb-mkscene: the basis mesh has %d eye and %d mouth openings (2 and 1 expected)\n", eyes, mouths); return -1; }
    c.resize(3 * (f.nv + f.holes.size()), 0.0);
    f.m = c;
    f.face_w_px = std::hypot(lx[16] - lx[0], ly[16] - ly[0]);
    return 0;
}

void sf_project(const sf_face &f, const double *w, const sf_pose &pose, double ox, double oy, sf_frame &out)
{
    const struct blend_basis *b = f.basis;
    const int nv = f.nv, nh = (int)f.holes.size();
    std::vector<double> e(f.m.begin(), f.m.begin() + 3 * nv);
    if (w)
        for (int t = 0; t < b->n_targets; t++) {
            if (w[t] == 0.0) continue;
            const int16_t *dv = b->dv_mm_q10 + (long)t * nv * 3;
            for (int k = 0; k < 3 * nv; k++) e[k] += w[t] * dv[k] / 1024.0 * (k % 3 ? -1.0 : 1.0);
        }
    const double d2r = M_PI / 180.0;
    double rc[3][3], rphi[3][3], r[3][3];
    rot_ypr(pose.yaw_deg * d2r, pose.pitch_deg * d2r, pose.roll_deg * d2r, rc);
    rot_ypr(0, 0, f.phi, rphi);
    rot_mul(rc, rphi, r);
    double piv[3];
    for (int i = 0; i < 3; i++) piv[i] = rphi[i][0] * PIVOT[0] + rphi[i][1] * PIVOT[1] + rphi[i][2] * PIVOT[2];
    auto place = [&](const double *p, double &u, double &v, double &z) {
        double q[3];
        for (int i = 0; i < 3; i++) q[i] = r[i][0] * (p[0] - PIVOT[0]) + r[i][1] * (p[1] - PIVOT[1]) + r[i][2] * (p[2] - PIVOT[2]) + piv[i];
        u = f.s * q[0] + f.tx + ox;
        v = f.s * q[1] + f.ty + oy;
        z = f.z0 + q[2];
    };
    out.u.assign(nv + nh, 0); out.v.assign(nv + nh, 0); out.z.assign(nv + nh, 0);
    for (int i = 0; i < nv; i++) place(&e[3 * i], out.u[i], out.v[i], out.z[i]);
    const double zero[3] = { 0, 0, 0 };
    place(zero, out.centroid_u, out.centroid_v, out.centroid_z);
    const double *lu = &e[3 * f.lm[62]], *ll = &e[3 * f.lm[66]];
    double gap_mm = std::sqrt((lu[0] - ll[0]) * (lu[0] - ll[0]) + (lu[1] - ll[1]) * (lu[1] - ll[1]) + (lu[2] - ll[2]) * (lu[2] - ll[2]));
    for (int h = 0; h < nh; h++) {
        double su = 0, sv = 0, sz = 0;
        for (int v : f.holes[h]) { su += out.u[v]; sv += out.v[v]; sz += out.z[v]; }
        double n = (double)f.holes[h].size();
        out.u[nv + h] = su / n; out.v[nv + h] = sv / n; out.z[nv + h] = sz / n;
        if (f.hole_kind[h] == 2) out.z[nv + h] += std::min(25.0, 1.5 * gap_mm);   // the mouth's inside
    }
    for (int k = 0; k < 68; k++) { out.lm_x[k] = out.u[f.lm[k]]; out.lm_y[k] = out.v[f.lm[k]]; }
    out.mouth_gap_px = std::hypot(out.lm_x[62] - out.lm_x[66], out.lm_y[62] - out.lm_y[66]);
}

void sf_raster(const sf_face &f, const sf_frame &fr, cv::Mat &depth_mm, cv::Mat *tri_id, cv::Mat *bary)
{
    const int w = depth_mm.cols, h = depth_mm.rows;
    depth_mm.setTo(0);
    if (tri_id) tri_id->setTo(-1);
    const std::vector<double> &u = fr.u, &vv = fr.v, &zz = fr.z;
    for (size_t t = 0; t + 2 < f.tri.size(); t += 3) {
        int i0 = f.tri[t], i1 = f.tri[t + 1], i2 = f.tri[t + 2];
        double x0 = std::floor(std::min({ u[i0], u[i1], u[i2] })), x1 = std::ceil(std::max({ u[i0], u[i1], u[i2] }));
        double y0 = std::floor(std::min({ vv[i0], vv[i1], vv[i2] })), y1 = std::ceil(std::max({ vv[i0], vv[i1], vv[i2] }));
        double den = (vv[i1] - vv[i2]) * (u[i0] - u[i2]) + (u[i2] - u[i1]) * (vv[i0] - vv[i2]);
        if (std::fabs(den) < 1e-9) continue;
        for (int y = std::max(0, (int)y0); y <= std::min(h - 1, (int)y1); y++)
            for (int x = std::max(0, (int)x0); x <= std::min(w - 1, (int)x1); x++) {
                double l0 = ((vv[i1] - vv[i2]) * (x - u[i2]) + (u[i2] - u[i1]) * (y - vv[i2])) / den;
                double l1 = ((vv[i2] - vv[i0]) * (x - u[i2]) + (u[i0] - u[i2]) * (y - vv[i2])) / den;
                double l2 = 1 - l0 - l1;
                if (l0 < 0 || l1 < 0 || l2 < 0) continue;
                float z = (float)(l0 * zz[i0] + l1 * zz[i1] + l2 * zz[i2]);
                float &o = depth_mm.at<float>(y, x);
                if (o == 0 || z < o) {
                    o = z;
                    if (tri_id) tri_id->at<int>(y, x) = (int)(t / 3);
                    if (bary) bary->at<cv::Vec2f>(y, x) = cv::Vec2f((float)l0, (float)l1);
                }
            }
    }
}

int sf_warp(const sf_face &f, const sf_frame &fr0, const sf_frame &fr, const cv::Mat &src, cv::Mat &dst)
{
    const int w = src.cols, h = src.rows;
    cv::Mat depth(h, w, CV_32F), tri(h, w, CV_32S), bary(h, w, CV_32FC2);
    sf_raster(f, fr, depth, &tri, &bary);
    cv::Mat disp(h, w, CV_32FC2, cv::Scalar(0, 0)), mask(h, w, CV_32F, cv::Scalar(0));
    cv::Mat outside(h, w, CV_8U, cv::Scalar(1));
    int n_face = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            int t = tri.at<int>(y, x);
            if (t < 0) continue;
            const cv::Vec2f l = bary.at<cv::Vec2f>(y, x);
            int i0 = f.tri[3 * t], i1 = f.tri[3 * t + 1], i2 = f.tri[3 * t + 2];
            double l2 = 1.0 - l[0] - l[1];
            double sx = l[0] * fr0.u[i0] + l[1] * fr0.u[i1] + l2 * fr0.u[i2];
            double sy = l[0] * fr0.v[i0] + l[1] * fr0.v[i1] + l2 * fr0.v[i2];
            disp.at<cv::Vec2f>(y, x) = cv::Vec2f((float)(sx - x), (float)(sy - y));
            mask.at<float>(y, x) = 1;
            outside.at<uchar>(y, x) = 0;
            n_face++;
        }
    // push-pull: the face's displacement, extended over the rest of the frame at ever coarser scales
    std::vector<cv::Mat> pv{ disp.clone() }, pw{ mask.clone() };
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) pv[0].at<cv::Vec2f>(y, x) *= mask.at<float>(y, x);
    while (pv.back().cols > 8 && pv.back().rows > 8) {
        cv::Mat a, b;
        cv::pyrDown(pv.back(), a);
        cv::pyrDown(pw.back(), b);
        pv.push_back(a);
        pw.push_back(b);
    }
    cv::Mat fill(pv.back().size(), CV_32FC2);
    for (int y = 0; y < fill.rows; y++)
        for (int x = 0; x < fill.cols; x++) {
            float wt = pw.back().at<float>(y, x);
            fill.at<cv::Vec2f>(y, x) = wt > 1e-6f ? pv.back().at<cv::Vec2f>(y, x) / wt : cv::Vec2f(0, 0);
        }
    for (int l = (int)pv.size() - 2; l >= 0; l--) {
        cv::Mat up;
        cv::pyrUp(fill, up, pv[l].size());
        fill.create(pv[l].size(), CV_32FC2);
        for (int y = 0; y < fill.rows; y++)
            for (int x = 0; x < fill.cols; x++) {
                float wt = pw[l].at<float>(y, x), c = std::min(1.0f, 2.0f * wt);
                cv::Vec2f m = wt > 1e-6f ? pv[l].at<cv::Vec2f>(y, x) / wt : cv::Vec2f(0, 0);
                fill.at<cv::Vec2f>(y, x) = c * m + (1.0f - c) * up.at<cv::Vec2f>(y, x);
            }
    }
    cv::Mat dist;
    cv::distanceTransform(outside, dist, cv::DIST_L2, cv::DIST_MASK_5);
    const double fade_px = std::max(8.0, 0.6 * f.face_w_px);
    // the rest of the head (hair, ears) follows the face's translation, fading out at an ellipse
    // around the head; for expressions that translation is nearly 0
    const cv::Vec2f rigid((float)(fr0.centroid_u - fr.centroid_u), (float)(fr0.centroid_v - fr.centroid_v));
    const double hx = fr0.centroid_u, hy = fr0.centroid_v - 0.15 * f.face_w_px, hrx = 0.85 * f.face_w_px, hry = 1.05 * f.face_w_px;
    auto smooth = [](double s) { s = std::max(0.0, std::min(1.0, s)); return s * s * (3.0 - 2.0 * s); };
    cv::Mat mapx(h, w, CV_32F), mapy(h, w, CV_32F);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            cv::Vec2f d = tri.at<int>(y, x) >= 0 ? disp.at<cv::Vec2f>(y, x) : fill.at<cv::Vec2f>(y, x);
            if (tri.at<int>(y, x) < 0) {
                double sf = smooth(1.0 - dist.at<float>(y, x) / fade_px);
                double r = std::hypot((x - hx) / hrx, (y - hy) / hry), sh = smooth((1.1 - r) / 0.3);
                d = d * (float)sf + rigid * (float)((1.0 - sf) * sh);
            }
            mapx.at<float>(y, x) = (float)x + d[0];
            mapy.at<float>(y, x) = (float)y + d[1];
        }
    cv::remap(src, dst, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    // the opened mouth: darker the wider it opens beyond the photograph's own opening
    double alpha = std::min(0.9, std::max(0.0, 2.0 * (1.0 - (fr0.mouth_gap_px + 1.0) / (fr.mouth_gap_px + 1.0))));
    if (alpha > 0) {
        const cv::Vec3f dark(30, 22, 48);   // BGR, a shadowed mouth
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++) {
                int t = tri.at<int>(y, x);
                if (t < 0 || f.kind[t] != 2) continue;
                // fan triangles are (rim, rim, centre): darker away from the lips
                const cv::Vec2f l = bary.at<cv::Vec2f>(y, x);
                double a = alpha * std::min(1.0, 0.4 + 1.5 * (1.0 - l[0] - l[1]));
                cv::Vec3b &p = dst.at<cv::Vec3b>(y, x);
                for (int c = 0; c < 3; c++) p[c] = cv::saturate_cast<uchar>((1 - a) * p[c] + a * dark[c]);
            }
    }
    return n_face;
}
