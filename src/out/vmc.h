/* SPDX-License-Identifier: Apache-2.0 */
/* vmc.h — what the PC avatar apps read: VMC (OSC over UDP) and iFacialMocap's UDP text.
 *
 *   uint8_t d[VMC_MAX_DGRAMS][VMC_DGRAM_MAX]; size_t len[VMC_MAX_DGRAMS];
 *   int n = vmc_build(face_or_NULL, t_s, d, len);       n datagrams, each one OSC bundle
 *   int k = ifm_build(face_or_NULL, text, sizeof text); one datagram of text
 *
 * VMC (VirtualMotionCaptureProtocol, the box as a Performer/Assistant sending to port 39539): per
 * frame, bundles of at most VMC_DGRAM_MAX bytes (the UDP payload of a 1500-byte Ethernet MTU):
 *   /VMC/Ext/OK iiii      1 (loaded), 3 (calibrated), 0 (normal mode), 1 tracking / 0 no face
 *   /VMC/Ext/T f          seconds since the outputs started
 *   /VMC/Ext/Bone/Pos sfffffff  "Head", local position (0, VMC_HEAD_Y_M, 0) m, rotation x, y, z, w
 *   /VMC/Ext/Blend/Val sf the 52 ARKit names (perfect sync), then the VRM 0.x presets Blink_L,
 *                         Blink_R, A, I, U, E, O, Joy, Angry, Sorrow, Fun; weights 0..1
 *   /VMC/Ext/Blend/Apply  once, the last element of the last bundle
 * With no face: tracking 0 and every weight 0 (the avatar relaxes), head rotation identity.
 * Head rotation: Unity's left-handed, y-up frame, the avatar mirroring the person (turning to
 * their right turns the avatar to its right): q = Ry(yaw) Rx(pitch) Rz(roll) with our pose angles
 * (pose.h), i.e. Unity's Quaternion.Euler(pitch, yaw, roll).
 * VRM presets from the ARKit weights (a heuristic after EMFACS prototypes): Blink_L/R = eyeBlink,
 * A = jawOpen, I = mouthStretch, U = mouthPucker, E = mouthLowerDown, O = mouthFunnel (L/R averaged),
 * Joy = min(cheekSquint, mouthSmile), Angry = min(browDown, eyeSquint), Sorrow = min(browInnerUp,
 * mouthFrown), Fun = max(0, mouthSmile - cheekSquint).
 * iFacialMocap: "name-value|" for the 52 shapes (values 0..100; Left/Right suffixes as _L/_R, the
 * directions jawLeft/jawRight/mouthLeft/mouthRight as they are), then
 * "=head#pitch,yaw,roll,x,y,z|rightEye#0,0,0|leftEye#0,0,0|": degrees, and the head position in
 * metres from a point VMC_IFM_REF_MM in front of the camera (x right, y up, z towards the camera).
 * No allocation (float maths is fine here: the output thread, not the loop). */
#ifndef AVB_VMC_H
#define AVB_VMC_H
#include <stddef.h>
#include <stdint.h>
#include "out/proto_enc.h"

#define VMC_DGRAM_MAX 1472
#define VMC_MAX_DGRAMS 4
#define VMC_HEAD_Y_M 0.1f       /* Head bone local position above the neck, metres */
#define VMC_IFM_REF_MM 700
#define VMC_N_PRESETS 11
#define IFM_TEXT_MAX 1400

extern const char *const vmc_preset_names[VMC_N_PRESETS];

/* The 11 preset weights (0..1) from the 52 ARKit q15 weights. */
void vmc_presets(const int16_t *arkit_q15, float w[VMC_N_PRESETS]);
/* Head rotation quaternion x, y, z, w (Unity frame) from pose angles in 1/100 degree. */
void vmc_head_quat(int yaw_cdeg, int pitch_cdeg, int roll_cdeg, float q[4]);
int vmc_build(const struct proto_enc_face *f, double t_s, uint8_t d[VMC_MAX_DGRAMS][VMC_DGRAM_MAX],
              size_t len[VMC_MAX_DGRAMS]);
int ifm_build(const struct proto_enc_face *f, char *text, size_t cap);
#endif
