/* SPDX-License-Identifier: Apache-2.0 */
/* au_cfg.c — the [au] section schema (its own file so the settings tests link it alone). */
#include "au/au.h"
#include <string.h>

#define AS struct au_settings
const struct avb_cfg_key au_cfg_keys[] = {
    AVB_CFG_BOOL(AS, enabled, "true", "run the AU engine (measurements, per-person ranges, AU and ARKit weights) on every tracked face"),
    AVB_CFG_INT(AS, max_persons, 1, AU_MAX_PERSONS, "8", "person slots remembered (ranges learnt online), least recently seen evicted first"),
    AVB_CFG_INT(AS, refresh_budget, 0, 1000, "16", "k-means refreshes (one measurement of one person) per frame; bounds the work per frame"),
    AVB_CFG_INT(AS, kmeans_iters, 1, 8, "2", "Lloyd iterations of the 3-cluster weighted k-means per refresh"),
    AVB_CFG_DOUBLE(AS, half_life_s, 1, 600, "120", "half-life of a person's measurement histograms, seconds of observation at 30 fps"),
    AVB_CFG_DOUBLE(AS, prior_frames, 0, 10000, "30", "mass of the population min and max in each histogram, in frames of full sample weight (never decays)"),
    AVB_CFG_DOUBLE(AS, prior_rest_frames, 0, 10000, "4", "mass of the population rest, in frames (small: a new person's own rest takes over within a second or two)"),
    AVB_CFG_DOUBLE(AS, learn_gate_s, 0, 3600, "3", "after this much observation of a person, samples taken while a weight reads an expression learn at expressive_weight"),
    AVB_CFG_DOUBLE(AS, span_floor, 0.05, 1, "0.6", "a person's rest-to-max and rest-to-min spans are at least this fraction of the population's"),
    AVB_CFG_DOUBLE(AS, retain_s, 0, 86400, "60", "a person not seen for this long is forgotten (a track that returns within it keeps its ranges via au_link)"),
    AVB_CFG_DOUBLE(AS, dead_zone, 0, 0.5, "0.1", "two-sided weights with magnitude below this read 0 (the rest is rescaled so 1 stays 1)"),
    AVB_CFG_DOUBLE(AS, filter_min_hz, 0.05, 30, "0.45", "weight filter cutoff for small frame-to-frame changes (jitter on a held expression); scaled by 0.1 / sigma for samples noisier than 0.1"),
    AVB_CFG_INT(AS, near_mm, 300, 4000, "800", "full distance weight up to this head distance, then (near_mm / z)^2"),
    AVB_CFG_DOUBLE(AS, yaw_max_deg, 5, 90, "55", "frontality weight 1 - (yaw / yaw_max)^2: 0 at this yaw"),
    AVB_CFG_DOUBLE(AS, pitch_max_deg, 5, 90, "40", "frontality weight 1 - (pitch / pitch_max)^2: 0 at this pitch"),
    AVB_CFG_DOUBLE(AS, conf_min, 0, 1, "0.15", "sample weight below which a measurement neither learns nor moves its weight (held)"),
    AVB_CFG_DOUBLE(AS, landmark_noise_px, 0.01, 10, "0.3", "expected rms noise of the (smoothed) landmarks in pixels: each sample's uncertainty sigma comes from it, the distance and the pose"),
    AVB_CFG_DOUBLE(AS, attack_sigmas, 0, 20, "2", "noise band of the weight filter: the part of a change beyond attack_sigmas x sigma + 0.01 passes at once (an onset within the frame), inside it the filter settles at filter_min_hz"),
    AVB_CFG_DOUBLE(AS, noise_dead_zone, 0, 5, "0.5", "the dead zone grows by this many sigmas of the weight (noisy far or turned faces read 0 at rest)"),
    AVB_CFG_DOUBLE(AS, turn_sigma, 0, 1, "0.1", "uncertainty (IOD units) added in quadrature per unit of sin^2 yaw + sin^2 pitch: a turned head's pose and landmarks err (the pose under-reads a turn, the landmark model leans to the frontal shape), so its weights are held unless the change is large"),
    AVB_CFG_DOUBLE(AS, expressive_weight, 0, 1, "0.25", "histogram weight of a sample taken while its two-sided weight reads an expression (smoothstep over |w2| 0.2..0.4): it still shapes min and max, but a held expression does not become the rest"),
    AVB_CFG_DOUBLE(AS, hold_yaw_deg, 1, 90, "90", "the nose-wing and mouth-corner-width weights (AU9, AU14, AU20) follow the face fully up to this yaw and are held from twice it (smoothstep between); 90 = never held. 5 takes the default scene's head-turn leak from 0.51 to 0.24 but the synthetic faces' AU9 r from 0.45 to 0.19 (docs/au.md 9)"),
    AVB_CFG_DOUBLE(AS, hold_pitch_deg, 1, 90, "90", "the same hold for pitch: full up to this, held from twice it; 90 = never held"),
    AVB_CFG_DOUBLE(AS, range_step, 0.01, 1, "0.25", "once a person is known (learn_gate_s), each k-means refresh moves the centroids by this share of its step (below 1 the ranges hop less between near-equal modes of an expressive person, but a rest captured by an expression recovers more slowly: docs/au.md 9)"),
    AVB_CFG_BOOL(AS, point_depth, "false", "with depth, measure every landmark at its own lifted depth; false: the camera ray of the landmark cut with the face plane of the head frame (the rigid fit of the lifted stable points), which leaves the per-point depth noise out of the measurements (the default scene: about half the noise on a held expression, head-turn leak 0.51 -> 0.31; docs/au.md 9)"),
    AVB_CFG_DOUBLE(AS, trend_hz, 0.1, 30, "2", "cutoff of the weight filter's trend detector (the innovation, low-passed): noise averages out in it, an onset or a held new level does not"),
    AVB_CFG_DOUBLE(AS, follow_hz, 0, 60, "11", "weight filter cutoff while the trend of the frames before, agreeing with this frame's innovation, stays beyond 0.5..0.9 of the noise band (smoothstep): the last part of an onset is followed in 2..3 frames instead of settling at filter_min_hz; 0 = off"),
    AVB_CFG_DOUBLE(AS, follow_yaw_deg, 1, 90, "5", "the fast follow applies up to this yaw and not from twice it (smoothstep between): on a turned head the landmark errors are a persistent bias the trend would follow (without it the default scene's head-turn leak grew 0.47 -> 0.74)"),
    AVB_CFG_DOUBLE(AS, sym_yaw_deg, 1, 90, "4", "the nose-wing and mouth-width weights (AU9, AU14, AU20) are each side's own up to this yaw and the mean of the two sides from twice it (smoothstep between): a turned face's landmarks shift the mouth and the nose wings against the nose midline, one side up as the other goes down; 90 = always one-sided"),
    AVB_CFG_DOUBLE(AS, noise_floor, 0.05, 1, "0.25", "each person's rows learn their own landmark noise online (a robust running mean of the frame-to-frame change over the model's sigma); the weight filter's band and dead zone use that noise where it is below the model's, down to this share of it; the head-turn term is kept; 1 = off (the model's sigma only)"),
    AVB_CFG_BOOL(AS, pair_onset, "true", "left / right rows (brows, lids, nose wings, lip and mouth corners): the fast follow reads the two sides' onset ratios together where they agree in sign ((u_L + u_R) / sqrt 2, at most twice the weaker side's, the larger of that and the row's own), and the dead zone opens (onset_open) only as far as the other side moves the same way (a wink's coupled other eye and a turning head's mouth-width rows stay inside the zone); false = each row its own trend"),
    AVB_CFG_DOUBLE(AS, onset_open, 0, 1, "1", "share of the dead zone a consistent onset opens (the row's own trend of the frames before beyond 0.3..0.7 of the noise band, smoothstep, accumulated over the frames; for a left / right row as far as the other side moves the same way, pair_onset); it stays open while the filtered weight reads beyond the zone, closes over its lower half as the weight returns to rest, and on a turned head (follow_yaw_deg); it does not open while the head turns (0.5..1.5 degrees a frame); the brows' not while the eyes read closed, the eye, lid and nose-wing rows' never (the fit moves their points with the lids). The default scene: AU2 latency +3..4 -> +1 frame; 0 = off (the dead zone always)"),
    AVB_CFG_DOUBLE(AS, move_sigma, 0, 1, "0.05", "uncertainty (IOD units) added in quadrature to the nose-wing, mouth-corner, mouth-width and chin rows (AU9, AU12, AU14, AU15, AU17, AU20) while the head clearly turns (a steady turn of yaw or pitch from 1.15..1.65 degrees a frame, this frame's move and the trend of the frames before agreeing, or a first yaw step of 2..2.75 degrees the trend agrees with; the nose-wing and mouth-width pairs near-frontal only, sym_yaw_deg): the landmark fit lags a turning head and misplaces the mouth corners and the chin, so the filter's band and dead zone widen (the dead zone's sigma falls back slowly; the default scene's head-turn leak 0.162 -> 0.011, docs/au.md 9); 0 = off"),
    { 0 },
};
#undef AS

void au_settings_default(struct au_settings *s)
{
    struct avb_cfg_section sec = { "au", au_cfg_keys, 0, "", NULL };
    memset(s, 0, sizeof *s);
    avb_config_defaults(&sec, 1, s);
}
