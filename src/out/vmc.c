/* SPDX-License-Identifier: Apache-2.0 */
/* vmc.c — VMC bundles and iFacialMocap text for the PC avatar apps (vmc.h). */
#include "out/vmc.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "out/osc.h"

const char *const vmc_preset_names[VMC_N_PRESETS] = { "Blink_L", "Blink_R", "A", "I", "U", "E", "O",
                                                      "Joy", "Angry", "Sorrow", "Fun" };

static float w01(int16_t q) { return q <= 0 ? 0.0f : q / 32767.0f; }
static float avg2(const int16_t *a, int l, int r) { return 0.5f * (w01(a[l]) + w01(a[r])); }
static float minf(float a, float b) { return a < b ? a : b; }

void vmc_presets(const int16_t *a, float w[VMC_N_PRESETS])
{
    float smile = avg2(a, PROTO_ARKIT_mouthSmileLeft, PROTO_ARKIT_mouthSmileRight);
    float cheek = avg2(a, PROTO_ARKIT_cheekSquintLeft, PROTO_ARKIT_cheekSquintRight);
    w[0] = w01(a[PROTO_ARKIT_eyeBlinkLeft]);
    w[1] = w01(a[PROTO_ARKIT_eyeBlinkRight]);
    w[2] = w01(a[PROTO_ARKIT_jawOpen]);
    w[3] = avg2(a, PROTO_ARKIT_mouthStretchLeft, PROTO_ARKIT_mouthStretchRight);
    w[4] = w01(a[PROTO_ARKIT_mouthPucker]);
    w[5] = avg2(a, PROTO_ARKIT_mouthLowerDownLeft, PROTO_ARKIT_mouthLowerDownRight);
    w[6] = w01(a[PROTO_ARKIT_mouthFunnel]);
    w[7] = minf(cheek, smile);
    w[8] = minf(avg2(a, PROTO_ARKIT_browDownLeft, PROTO_ARKIT_browDownRight),
                avg2(a, PROTO_ARKIT_eyeSquintLeft, PROTO_ARKIT_eyeSquintRight));
    w[9] = minf(w01(a[PROTO_ARKIT_browInnerUp]), avg2(a, PROTO_ARKIT_mouthFrownLeft, PROTO_ARKIT_mouthFrownRight));
    w[10] = smile > cheek ? smile - cheek : 0.0f;
}

static void qmul(const double a[4], const double b[4], double o[4])
{
    o[0] = a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1];
    o[1] = a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0];
    o[2] = a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3];
    o[3] = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
}

void vmc_head_quat(int yaw_cdeg, int pitch_cdeg, int roll_cdeg, float q[4])
{
    const double k = M_PI / 18000.0 / 2.0;
    double y = yaw_cdeg * k, p = pitch_cdeg * k, r = roll_cdeg * k;
    double qy[4] = { 0, sin(y), 0, cos(y) }, qx[4] = { sin(p), 0, 0, cos(p) }, qz[4] = { 0, 0, sin(r), cos(r) };
    double t[4], o[4];
    qmul(qy, qx, t);
    qmul(t, qz, o);
    for (int i = 0; i < 4; i++) q[i] = (float)o[i];
}

struct sender {
    uint8_t (*d)[VMC_DGRAM_MAX];
    size_t *len;
    int n;
    struct osc_bundle b;
};

static void next_bundle(struct sender *s)
{
    if (s->n > 0) s->len[s->n - 1] = s->b.len;
    osc_bundle_init(&s->b, s->d[s->n], VMC_DGRAM_MAX, OSC_TT_IMMEDIATE);
    s->n++;
}

static int add(struct sender *s, const uint8_t *m, int n)
{
    if (n < 0) return -1;
    if (osc_bundle_add(&s->b, m, (size_t)n) == 0) return 0;
    if (s->n == VMC_MAX_DGRAMS) return -1;
    next_bundle(s);
    return osc_bundle_add(&s->b, m, (size_t)n);
}

int vmc_build(const struct proto_enc_face *f, double t_s, uint8_t d[VMC_MAX_DGRAMS][VMC_DGRAM_MAX],
              size_t len[VMC_MAX_DGRAMS])
{
    static const int16_t zero[PROTO_ARKIT_N];
    const int16_t *a = f ? f->arkit_q15 : zero;
    struct sender s = { d, len, 0, { 0 } };
    uint8_t m[128];
    float q[4] = { 0, 0, 0, 1 }, pw[VMC_N_PRESETS];
    int bad = 0;
    next_bundle(&s);
    bad |= add(&s, m, osc_msg(m, sizeof m, "/VMC/Ext/OK", "iiii", 1, 3, 0, f ? 1 : 0));
    bad |= add(&s, m, osc_msg(m, sizeof m, "/VMC/Ext/T", "f", t_s));
    if (f && !(f->flags & PROTO_F_NO_POSE)) vmc_head_quat(f->yaw_cdeg, f->pitch_cdeg, f->roll_cdeg, q);
    bad |= add(&s, m, osc_msg(m, sizeof m, "/VMC/Ext/Bone/Pos", "sfffffff", "Head", 0.0, (double)VMC_HEAD_Y_M, 0.0,
                              (double)q[0], (double)q[1], (double)q[2], (double)q[3]));
    for (int i = 0; i < PROTO_ARKIT_N; i++)
        bad |= add(&s, m, osc_msg(m, sizeof m, "/VMC/Ext/Blend/Val", "sf", proto_arkit_names[i], (double)w01(a[i])));
    vmc_presets(a, pw);
    for (int i = 0; i < VMC_N_PRESETS; i++)
        bad |= add(&s, m, osc_msg(m, sizeof m, "/VMC/Ext/Blend/Val", "sf", vmc_preset_names[i], (double)pw[i]));
    bad |= add(&s, m, osc_msg(m, sizeof m, "/VMC/Ext/Blend/Apply", ""));
    len[s.n - 1] = s.b.len;
    return bad ? -1 : s.n;
}

/* iFacialMocap's name: Left/Right as _L/_R, except the four direction shapes. */
static void ifm_name(const char *n, char *out, size_t cap)
{
    size_t l = strlen(n);
    int dir = !strcmp(n, "jawLeft") || !strcmp(n, "jawRight") || !strcmp(n, "mouthLeft") || !strcmp(n, "mouthRight");
    if (!dir && l > 4 && !strcmp(n + l - 4, "Left")) snprintf(out, cap, "%.*s_L", (int)(l - 4), n);
    else if (!dir && l > 5 && !strcmp(n + l - 5, "Right")) snprintf(out, cap, "%.*s_R", (int)(l - 5), n);
    else snprintf(out, cap, "%s", n);
}

int ifm_build(const struct proto_enc_face *f, char *text, size_t cap)
{
    static const int16_t zero[PROTO_ARKIT_N];
    const int16_t *a = f ? f->arkit_q15 : zero;
    size_t o = 0;
    char nm[48];
    for (int i = 0; i < PROTO_ARKIT_N; i++) {
        ifm_name(proto_arkit_names[i], nm, sizeof nm);
        int v = a[i] <= 0 ? 0 : (a[i] * 100 + 16383) / 32767;
        int k = snprintf(text + o, cap - o, "%s-%d|", nm, v);
        if (k < 0 || (size_t)k >= cap - o) return -1;
        o += (size_t)k;
    }
    double rx = 0, ry = 0, rz = 0, px = 0, py = 0, pz = 0;
    if (f && !(f->flags & PROTO_F_NO_POSE)) {
        rx = f->pitch_cdeg / 100.0;
        ry = f->yaw_cdeg / 100.0;
        rz = f->roll_cdeg / 100.0;
        px = f->t_mm[0] / 1000.0;
        py = -f->t_mm[1] / 1000.0;
        pz = (VMC_IFM_REF_MM - f->t_mm[2]) / 1000.0;
    }
    int k = snprintf(text + o, cap - o, "=head#%.2f,%.2f,%.2f,%.4f,%.4f,%.4f|rightEye#0.00,0.00,0.00|leftEye#0.00,0.00,0.00|",
                     rx, ry, rz, px, py, pz);
    if (k < 0 || (size_t)k >= cap - o) return -1;
    return (int)(o + (size_t)k);
}
