/* SPDX-License-Identifier: Apache-2.0 */
/* scene_script.h — the expression script of a synthetic scene (avb-mkscene --script): weights of
 * blendshape basis targets and the head pose over time. Host tool code (malloc, stdio).
 *
 * Text format, one statement per line, '#' starts a comment:
 *   fps 30                     frames per second, 1..240 (default 30)
 *   duration 14                seconds (default: the time of the last key); frames = round(duration * fps)
 *   key T NAME=V ...           at T seconds, channel NAME has value V
 *   pulse T RISE HOLD FALL NAME=V ...
 *                              shorthand for four keys of each NAME: 0 at T, V at T+RISE, V at
 *                              T+RISE+HOLD, 0 at T+RISE+HOLD+FALL (seconds)
 * NAME is a basis target (AU12, jawOpen, eyeBlinkLeft: `avatarbox basis --list`), weight V in
 * [-1, 1], or a head rotation in degrees: yaw (|V| <= 60; positive turns the nose towards image
 * left), pitch (|V| <= 45; positive: nose down), roll (|V| <= 45; positive: clockwise in the
 * image), the conventions of src/pose/pose.h.
 * Every channel is 0 at t = 0, linear between its keys and holds its last value. Keys of one
 * channel come in non-decreasing time (two keys at one time make a step).
 * Worked example: "pulse 1.0 0.2 0.5 0.3 AU12=1" -> AU12 is 0 until 1.0 s, 0.5 at 1.1 s, 1 from
 * 1.2 s to 1.7 s, 0.5 at 1.85 s, 0 from 2.0 s on.
 * Errors are printed to stderr as "FILE:LINE: what" and the parse returns -EINVAL. */
#ifndef AVB_SCENE_SCRIPT_H
#define AVB_SCENE_SCRIPT_H
#ifdef __cplusplus
extern "C" {
#endif

#define SS_MAX_CHANNELS 64
#define SS_NAME_LEN 32

enum ss_kind { SS_TARGET = 0, SS_YAW, SS_PITCH, SS_ROLL };

struct ss_key { double t_s, v; };

struct ss_channel {
    char name[SS_NAME_LEN];
    enum ss_kind kind;
    int n_keys, cap_keys;
    struct ss_key *keys;
};

struct ss_script {
    int fps;
    double duration_s;
    int n_channels;                          /* in order of first mention */
    struct ss_channel ch[SS_MAX_CHANNELS];
};

/* Decides whether NAME is a target the renderer knows (ctx: e.g. the basis). */
typedef int (*ss_name_ok_fn)(void *ctx, const char *name);

/* Parses NUL-terminated text; what names it in errors. name_ok NULL accepts every target name. */
int ss_parse(struct ss_script *s, const char *text, const char *what, ss_name_ok_fn name_ok, void *ctx);
/* Reads and parses a file (up to 1 MiB). Returns 0, -errno or -EINVAL. */
int ss_load(struct ss_script *s, const char *path, ss_name_ok_fn name_ok, void *ctx);
void ss_free(struct ss_script *s);

static inline int ss_frames(const struct ss_script *s)
{
    int n = (int)(s->duration_s * s->fps + 0.5);
    return n < 1 ? 1 : n;
}
/* Value of channel c at t seconds. */
double ss_sample(const struct ss_channel *c, double t_s);
/* Value of the channel named name at t (0 when the script does not mention it). */
double ss_value(const struct ss_script *s, const char *name, double t_s);
#ifdef __cplusplus
}
#endif
#endif
