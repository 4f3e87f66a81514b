/* SPDX-License-Identifier: Apache-2.0 */
// scene_face.hpp — the face of a synthetic scene (avb-mkscene): the canonical face mesh of the
// blendshape basis fitted to a photograph's 68 landmarks, then deformed by basis weights and
// turned by a head pose, giving per frame a warped photograph, a face depth map and the 68
// projected landmarks that all come from the same mesh. Host tool (OpenCV, heap).
//
// Frames and units. Model frame = src/pose/pose.h's: mm, x towards the subject's left (image
// right), y down, z away from the camera, origin at the centroid of landmarks 17..67 of the
// canonical mesh. The basis (+x left, +y up, +z out) maps to it as (x, -y, -z).
// Fit: a 2D similarity (s px/mm, in-plane angle phi, translation) of the canonical landmarks 17..67
// onto the photograph's, then a thin-plate spline in the model's x-y plane that moves all 68
// landmark vertices exactly onto the photograph's points (the personalised neutral mesh m'); z
// stays the canonical one. The face sits at z0 = f / s mm (pinhole: 525 px focal length).
// Projection (weak perspective at z0): u = s * P.x + t.x, v = s * P.y + t.y, depth = z0 + P.z, with
//   P = Rc * (Rz(phi) * (m' + dm - pivot)) + Rz(phi) * pivot,   Rc = Ry(yaw) Rx(pitch) Rz(roll),
// dm the basis displacement at the frame's weights (model axes), pivot = (0, 20, 90) mm (the head
// turns about a point behind the face, near the top of the neck). The head pose of a frame is
// therefore Ry(yaw) Rx(pitch) Rz(roll + phi): the photograph's own in-plane angle is part of it, its
// out-of-plane pose is taken as frontal.
// Warp: backward, over the projected triangles (the basis's 852 plus fans that close the eyes and
// the mouth, z-buffered): an output pixel takes the photograph's colour at the same barycentric
// position of the neutral triangle. Outside the face, the displacement is extended smoothly
// (push-pull over an image pyramid) and fades out within 0.6 face widths, so hair, ears and neck
// are dragged along a little and nothing tears. A frontal photograph warped to a large yaw is an
// approximation: the far cheek is compressed, the near one stretched, nothing hidden in the
// photograph appears. The opened mouth darkens with its opening (no teeth, no tongue).
#ifndef AVB_SCENE_FACE_HPP
#define AVB_SCENE_FACE_HPP
#include <opencv2/core.hpp>
#include <string>
#include <vector>
extern "C" {
#include "blend/blend_basis.h"
}

struct sf_pose { double yaw_deg, pitch_deg, roll_deg; };

struct sf_face {
    const struct blend_basis *basis;
    int nv;                          // mesh vertices (the basis's); fan centres follow at nv..
    std::vector<double> m;           // personalised neutral, model frame, mm, 3 per vertex
    std::vector<int> tri;            // 3 per triangle: basis triangles, then the fans
    std::vector<unsigned char> kind; // per triangle: 0 skin, 1 eye opening, 2 mouth opening
    std::vector<std::vector<int>> holes;   // vertex loops of the eye and mouth openings
    std::vector<int> hole_kind;
    int lm[68];
    double s, phi, z0;               // px per mm, in-plane angle (rad), distance of the centroid (mm)
    double tx, ty;                   // image position of the model origin (px)
    double fit_rms_px;               // the similarity's residual before the spline
    double face_w_px;                // contour width 0..16 (px)
};

// The geometry of one rendered frame (image coordinates of the fit's image plus the offset).
struct sf_frame {
    std::vector<double> u, v, z;     // per vertex (incl. fan centres): px, px, mm
    double lm_x[68], lm_y[68];
    double centroid_u, centroid_v, centroid_z;
    double mouth_gap_px;             // inner lip distance 62-66
};

// Fits the basis mesh to 68 points (image px). Returns 0 or -1 with a message on stderr.
int sf_fit(sf_face &f, const struct blend_basis *b, const double *lx, const double *ly);
// Projects the face with weights w[n_targets] (NULL: neutral) and pose, shifted by (ox, oy) px.
void sf_project(const sf_face &f, const double *w, const sf_pose &pose, double ox, double oy, sf_frame &out);
// Z-buffers the triangles into depth_mm (CV_32F, 0 = not the face; the mouth opening is set back
// behind the lips as it opens) and, when tri_id is not NULL, the front triangle (CV_32S, -1 none)
// and its barycentrics (CV_32FC2: l0, l1).
void sf_raster(const sf_face &f, const sf_frame &fr, cv::Mat &depth_mm, cv::Mat *tri_id, cv::Mat *bary);
// Warps src (the frame with the photograph, neutral face at fr0) so that the face follows fr;
// writes the warped image to dst and returns the number of face pixels.
int sf_warp(const sf_face &f, const sf_frame &fr0, const sf_frame &fr, const cv::Mat &src, cv::Mat &dst);
#endif
