/* SPDX-License-Identifier: Apache-2.0 */
/* trk_euro.c — the one-euro filter (Casiez et al. 2012) in fixed point (track.h). */
#include "track/track.h"

#define TWO_PI_Q16 411775 /* round(2 pi 2^16) */

/* alpha = r / (1 + r), r = 2 pi fc te; Q16. */
static q16_t euro_alpha(q16_t fc_q16, q16_t te_q16)
{
    q16_t r = q16_mul(q16_mul(TWO_PI_Q16, fc_q16), te_q16);
    if (r <= 0) return 0;
    return q16_div(r, q16_add(r, Q16_ONE));
}

int32_t trk_euro_step(struct trk_euro *f, const struct trk_euro_params *p, int32_t x_q16, q16_t te_q16)
{
    if (!f->primed || te_q16 <= 0) {
        if (!f->primed) {
            f->x_q16 = x_q16;
            f->dx_q16 = 0;
            f->primed = 1;
        }
        return f->x_q16;
    }
    /* derivative of the signal against the last filtered value, px/s */
    q16_t dx = q16_div(q16_sub(x_q16, f->x_q16), te_q16);
    q16_t ad = euro_alpha(p->d_cutoff_q16, te_q16);
    f->dx_q16 = q16_add(f->dx_q16, q16_mul(ad, q16_sub(dx, f->dx_q16)));
    q16_t adx = f->dx_q16 < 0 ? q16_sub(0, f->dx_q16) : f->dx_q16;
    q16_t fc = q16_add(p->min_cutoff_q16, q16_mul(p->beta_q16, adx));
    q16_t a = euro_alpha(fc, te_q16);
    f->x_q16 = q16_add(f->x_q16, q16_mul(a, q16_sub(x_q16, f->x_q16)));
    return f->x_q16;
}
