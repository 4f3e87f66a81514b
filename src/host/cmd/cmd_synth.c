/* SPDX-License-Identifier: Apache-2.0 */
/* cmd_synth.c — `avatarbox synth OUT.pcap --depth FILE --bayer FILE|--rgb FILE [options]`: writes a
 * usbmon capture of a Kinect v1 built from frames (src/host/capture/cap_synth.h), and the
 * faults it injected to OUT.pcap.faults. Format: docs/capture-format.md. Both are written to
 * temporary files renamed at the end; an existing OUT.pcap is refused unless --force. */
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "app/commands.h"
#include "capture/cap_frames.h"
#include "capture/cap_synth.h"

static void usage(FILE *f)
{
    fprintf(f,
        "usage: avatarbox synth OUT.pcap --depth FILE --bayer FILE|--rgb FILE [options]\n"
        "  FILE: a frame file, a comma list, a list file (*.txt, *.lst) or a directory (fakenect dirs too)\n"
        "  --frames N            frames per stream (default: the longer input sequence)\n"
        "  --no-depth, --no-video  leave a stream off\n"
        "  --model 1414|1473|k4w  (default 1414)   --serial S   --kinects N (1..4, enumerated)\n"
        "  --seed N              PRNG seed of every random fault (default 1)\n"
        "  --loss RATE           independent packet loss, both streams (0..1)\n"
        "  --burst LEN@FRAME     LEN lost depth packets from packet 100 of FRAME\n"
        "  --bad-magic N  --bad-flag N  --seq-jump N  --truncate N   N packets at random positions\n"
        "  --stall FRAME[:URBS]  depth endpoint stalls (-EPIPE) for URBS transfers (default 8)\n"
        "  --unplug FRAME[:PKT]  the device leaves at depth packet PKT (default 121) of FRAME\n"
        "  --unplug-status shutdown|nodev   completion status after the unplug (default shutdown)\n"
        "  --replug FRAME[:GAP_MS]  the device leaves at depth packet 121 of FRAME and comes back GAP_MS\n"
        "                        later (default 500; 1..600000), then streams frame FRAME+1 on (repeatable)\n"
        "  --hotplug N           N such cycles spread evenly over the frames (gap --hotplug-gap MS, default 500)\n"
        "  --faults FILE         fault sidecar (default OUT.pcap.faults)\n"
        "  --force               overwrite an existing OUT.pcap\n");
}

struct sidecar { FILE *f; char tmp[4200]; const char *path; };

/* The sidecar goes to PATH.tmp.PID, renamed at the end (a device such as /dev/null directly). */
static int sidecar_open(struct sidecar *sc, const char *path)
{
    struct stat st;
    int direct = stat(path, &st) == 0 && !S_ISREG(st.st_mode);
    sc->path = path;
    snprintf(sc->tmp, sizeof sc->tmp, direct ? "%s" : "%s.tmp.%d", path, (int)getpid());
    sc->f = fopen(sc->tmp, "w");
    if (!sc->f) { fprintf(stderr, "avatarbox synth: cannot create %s: %s\n", sc->tmp, strerror(errno)); return -errno; }
    if (direct) sc->tmp[0] = 0;
    return 0;
}

static int sidecar_close(struct sidecar *sc, int commit)
{
    int rc = ferror(sc->f) ? -EIO : 0;
    if (fclose(sc->f) != 0 && !rc) rc = -errno;
    if (!sc->tmp[0]) return rc;
    if (commit && !rc && rename(sc->tmp, sc->path) != 0) rc = -errno;
    if (rc && commit) fprintf(stderr, "avatarbox synth: cannot write %s: %s\n", sc->path, strerror(-rc));
    if (!commit || rc) unlink(sc->tmp);
    return rc;
}

static void on_fault(void *ctx, const struct cap_fault_event *e)
{
    struct sidecar *sc = ctx;
    if (sc->f)
        fprintf(sc->f, "%s\t0x%02x\t%u\t%u\t%u\t%llu\t0x%016llx\t%d\n", cap_fault_name(e->kind), e->endpoint,
                e->frame, e->packet, e->seq, (unsigned long long)e->record, (unsigned long long)e->urb_id, e->detail);
}

static int parse_u32(const char *opt, const char *s, uint32_t *v)
{
    char *end;
    errno = 0;
    unsigned long x = strtoul(s, &end, 0);
    if (errno || end == s || *end || x > 0xFFFFFFFEul) {
        fprintf(stderr, "avatarbox synth: %s: '%s' is not a number\n", opt, s);
        return -EINVAL;
    }
    *v = (uint32_t)x;
    return 0;
}

/* A number in lo..hi (unit names what it counts, for the message). */
static int parse_u32_in(const char *opt, const char *s, uint32_t lo, uint32_t hi, const char *unit, uint32_t *v)
{
    int rc = parse_u32(opt, s, v);
    if (!rc && (*v < lo || *v > hi)) {
        fprintf(stderr, "avatarbox synth: %s %s: want %u..%u %s\n", opt, s, lo, hi, unit);
        rc = -EINVAL;
    }
    return rc;
}

/* "A:B" or "A" (b keeps its default). */
static int parse_pair(const char *opt, const char *s, char sep, uint32_t *a, uint32_t *b)
{
    char buf[64];
    snprintf(buf, sizeof buf, "%s", s);
    char *c = strchr(buf, sep);
    if (c) *c = 0;
    if (parse_u32(opt, buf, a)) return -EINVAL;
    return c ? parse_u32(opt, c + 1, b) : 0;
}

static int add_fault(struct cap_synth_config *c, int kind, int stream, uint32_t frame, uint32_t pkt, uint32_t len)
{
    if (c->n_faults >= CAP_SYNTH_MAX_FAULTS) {
        fprintf(stderr, "avatarbox synth: more than %d faults\n", CAP_SYNTH_MAX_FAULTS);
        return -EINVAL;
    }
    c->faults[c->n_faults++] = (struct cap_fault_spec){ (uint8_t)kind, (uint8_t)stream, frame, pkt, len };
    return 0;
}

enum { O_DEPTH = 256, O_BAYER, O_RGB, O_FRAMES, O_MODEL, O_SERIAL, O_KINECTS, O_SEED, O_LOSS, O_BURST,
       O_BADMAGIC, O_BADFLAG, O_SEQJUMP, O_TRUNC, O_STALL, O_UNPLUG, O_UNPLUGST, O_FAULTS, O_NODEPTH, O_NOVIDEO,
       O_FORCE, O_REPLUG, O_HOTPLUG, O_HOTPLUG_GAP };

int cmd_synth(int argc, char **argv)
{
    static const struct option opts[] = {
        { "depth", 1, 0, O_DEPTH }, { "bayer", 1, 0, O_BAYER }, { "rgb", 1, 0, O_RGB },
        { "frames", 1, 0, O_FRAMES }, { "model", 1, 0, O_MODEL }, { "serial", 1, 0, O_SERIAL },
        { "kinects", 1, 0, O_KINECTS }, { "seed", 1, 0, O_SEED }, { "loss", 1, 0, O_LOSS },
        { "burst", 1, 0, O_BURST }, { "bad-magic", 1, 0, O_BADMAGIC }, { "bad-flag", 1, 0, O_BADFLAG },
        { "seq-jump", 1, 0, O_SEQJUMP }, { "truncate", 1, 0, O_TRUNC }, { "stall", 1, 0, O_STALL },
        { "unplug", 1, 0, O_UNPLUG }, { "unplug-status", 1, 0, O_UNPLUGST }, { "faults", 1, 0, O_FAULTS },
        { "no-depth", 0, 0, O_NODEPTH }, { "no-video", 0, 0, O_NOVIDEO }, { "force", 0, 0, O_FORCE },
        { "replug", 1, 0, O_REPLUG }, { "hotplug", 1, 0, O_HOTPLUG }, { "hotplug-gap", 1, 0, O_HOTPLUG_GAP },
        { "help", 0, 0, 'h' }, { 0, 0, 0, 0 } };
    struct cap_synth_config cfg;
    cap_synth_defaults(&cfg);
    const char *depth = NULL, *video = NULL, *faults_path = NULL;
    int rgb = 0, no_depth = 0, no_video = 0, force = 0;
    uint32_t frames = 0, counts[4] = { 0 }, v, a, b;
    static struct cap_hotplug_plan plan;
    uint32_t hotplug_n = 0, hotplug_gap = 500;
    int have_gap = 0, bad_opt = 0;
    plan.n = 0;
    int opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
        int rc = 0;
        switch (opt) {
        case O_DEPTH: depth = optarg; break;
        case O_BAYER: video = optarg; rgb = 0; break;
        case O_RGB: video = optarg; rgb = 1; break;
        case O_FRAMES: rc = parse_u32("--frames", optarg, &frames); break;
        case O_MODEL:
            if (!strcmp(optarg, "1414")) cfg.model = CAP_MODEL_1414;
            else if (!strcmp(optarg, "1473")) cfg.model = CAP_MODEL_1473;
            else if (!strcmp(optarg, "k4w") || !strcmp(optarg, "K4W")) cfg.model = CAP_MODEL_K4W;
            else { fprintf(stderr, "avatarbox synth: --model: '%s' is not 1414, 1473 or k4w\n", optarg); rc = -EINVAL; }
            break;
        case O_SERIAL: cfg.serial = optarg; break;
        case O_KINECTS: rc = parse_u32("--kinects", optarg, &v); cfg.n_kinects = v; break;
        case O_SEED: { char *e; cfg.seed = strtoull(optarg, &e, 0); if (*e) rc = parse_u32("--seed", optarg, &v); } break;
        case O_LOSS: {
            char *e;
            cfg.loss_rate = strtod(optarg, &e);
            if (*e || e == optarg || !(cfg.loss_rate >= 0 && cfg.loss_rate <= 1)) {
                fprintf(stderr, "avatarbox synth: --loss: '%s' is not a rate in 0..1\n", optarg);
                rc = -EINVAL;
            }
        } break;
        case O_BURST:
            a = 0; b = 0;
            rc = parse_pair("--burst", optarg, '@', &a, &b);
            if (!rc) rc = add_fault(&cfg, CAP_FAULT_BURST, CAP_STREAM_DEPTH, b, 100, a);
            break;
        case O_BADMAGIC: rc = parse_u32("--bad-magic", optarg, &counts[0]); break;
        case O_BADFLAG: rc = parse_u32("--bad-flag", optarg, &counts[1]); break;
        case O_SEQJUMP: rc = parse_u32("--seq-jump", optarg, &counts[2]); break;
        case O_TRUNC: rc = parse_u32("--truncate", optarg, &counts[3]); break;
        case O_STALL:
            a = 0; b = 0;
            rc = parse_pair("--stall", optarg, ':', &a, &b);
            if (!rc) rc = add_fault(&cfg, CAP_FAULT_STALL, CAP_STREAM_DEPTH, a, 0, b);
            break;
        case O_UNPLUG:
            a = 0; b = 0;
            rc = parse_pair("--unplug", optarg, ':', &a, &b);
            if (!rc) rc = add_fault(&cfg, CAP_FAULT_UNPLUG, CAP_STREAM_DEPTH, a, b, 0);
            break;
        case O_UNPLUGST:
            if (!strcmp(optarg, "shutdown")) cfg.unplug_status = -ESHUTDOWN;
            else if (!strcmp(optarg, "nodev")) cfg.unplug_status = -ENODEV;
            else { fprintf(stderr, "avatarbox synth: --unplug-status: '%s' is not shutdown or nodev\n", optarg); rc = -EINVAL; }
            break;
        case O_REPLUG:
            a = 0; b = 500;
            rc = parse_pair("--replug", optarg, ':', &a, &b);
            if (!rc && (b < 1 || b > CAP_HOTPLUG_GAP_MAX_MS)) {
                fprintf(stderr, "avatarbox synth: --replug %s: gap %u ms is out of range (1..%u ms)\n", optarg, b, CAP_HOTPLUG_GAP_MAX_MS);
                rc = -EINVAL;
            }
            if (!rc && plan.n >= CAP_HOTPLUG_MAX) { fprintf(stderr, "avatarbox synth: more than %d --replug\n", CAP_HOTPLUG_MAX); rc = -EINVAL; }
            if (!rc) plan.c[plan.n++] = (struct cap_hotplug_cycle){ a, 0, b };
            break;
        case O_HOTPLUG: rc = parse_u32_in("--hotplug", optarg, 1, CAP_HOTPLUG_MAX, "cycles", &hotplug_n); break;
        case O_HOTPLUG_GAP:
            rc = parse_u32_in("--hotplug-gap", optarg, 1, CAP_HOTPLUG_GAP_MAX_MS, "ms", &hotplug_gap);
            have_gap = 1;
            break;
        case O_FAULTS: faults_path = optarg; break;
        case O_NODEPTH: no_depth = 1; break;
        case O_NOVIDEO: no_video = 1; break;
        case O_FORCE: force = 1; break;
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 2;
        }
        if (rc) return 2;
    }
    if (optind != argc - 1) {
        fprintf(stderr, "avatarbox synth: expected exactly one output file\n");
        usage(stderr);
        return 2;
    }
    const char *out = argv[optind];
    if (!force && access(out, F_OK) == 0) {
        fprintf(stderr, "avatarbox synth: %s exists, not overwritten (--force overwrites it)\n", out);
        return 1;
    }
    if ((!no_depth && !depth) || (!no_video && !video)) {
        fprintf(stderr, "avatarbox synth: need --depth and --bayer/--rgb (or --no-depth/--no-video)\n");
        return 2;
    }
    struct cap_frame_seq *seqs[2] = { NULL, NULL };
    int rc = 0;
    if (!no_depth) rc = cap_frame_seq_open(depth, CAP_FRAMES_DEPTH, &seqs[0]);
    if (!rc && !no_video) rc = cap_frame_seq_open(video, rgb ? CAP_FRAMES_RGB : CAP_FRAMES_BAYER, &seqs[1]);
    if (rc) goto done;
    size_t longest = 0;
    for (int s = 0; s < 2; s++)
        if (seqs[s] && cap_frame_seq_count(seqs[s]) > longest) longest = cap_frame_seq_count(seqs[s]);
    if (!frames) frames = (uint32_t)longest;
    cfg.depth_frames = no_depth ? 0 : frames;
    cfg.video_frames = no_video ? 0 : frames;
    if (hotplug_n && plan.n) { fprintf(stderr, "avatarbox synth: --hotplug and --replug exclude each other\n"); rc = -EINVAL; bad_opt = 1; goto done; }
    if (have_gap && !hotplug_n) { fprintf(stderr, "avatarbox synth: --hotplug-gap needs --hotplug N\n"); rc = -EINVAL; bad_opt = 1; goto done; }
    if (hotplug_n) { /* cycle i leaves at frame (i + 1) * F / (N + 1): every segment keeps a frame or more */
        if (no_depth || frames < 2 * hotplug_n + 1) {
            fprintf(stderr, "avatarbox synth: --hotplug %u needs at least %u depth frames (2 per cycle + 1), the capture has %u\n",
                    hotplug_n, 2 * hotplug_n + 1, no_depth ? 0 : frames);
            rc = -EINVAL;
            bad_opt = 1;
            goto done;
        }
        for (uint32_t i = 0; i < hotplug_n; i++)
            plan.c[i] = (struct cap_hotplug_cycle){ (uint32_t)((uint64_t)(i + 1) * frames / (hotplug_n + 1)), 0, hotplug_gap };
        plan.n = hotplug_n;
    }
    for (unsigned i = 0; i < plan.n && !hotplug_n; i++) {
        if (no_depth || plan.c[i].frame + 1 >= frames) {
            fprintf(stderr, "avatarbox synth: --replug %u:%u: frame %u is beyond the capture's %u depth frames (the device must "
                    "leave at frame 0..%u, before the last)\n", plan.c[i].frame, plan.c[i].gap_ms, plan.c[i].frame,
                    no_depth ? 0 : frames, frames >= 2 ? frames - 2 : 0);
            rc = -EINVAL;
            bad_opt = 1;
            goto done;
        }
        if (i && plan.c[i].frame <= plan.c[i - 1].frame) {
            fprintf(stderr, "avatarbox synth: --replug %u: the frames of --replug must increase (previous %u)\n",
                    plan.c[i].frame, plan.c[i - 1].frame);
            rc = -EINVAL;
            bad_opt = 1;
            goto done;
        }
    }
    if (plan.n && (counts[0] || counts[1] || counts[2] || counts[3])) {
        fprintf(stderr, "avatarbox synth: --replug/--hotplug combine only with --loss, --seed and a final --unplug\n");
        rc = -EINVAL;
        bad_opt = 1;
        goto done;
    }
    static const int kinds[4] = { CAP_FAULT_BAD_MAGIC, CAP_FAULT_BAD_FLAG, CAP_FAULT_SEQ_JUMP, CAP_FAULT_TRUNCATE };
    for (int k = 0; k < 4 && !rc; k++)
        for (uint32_t i = 0; i < counts[k] && !rc; i++) {
            int stream = no_video ? CAP_STREAM_DEPTH : no_depth ? CAP_STREAM_VIDEO : (int)(i % 2);
            rc = add_fault(&cfg, kinds[k], stream, CAP_SYNTH_RANDOM, 0, 0);
        }
    if (rc) { rc = -EINVAL; goto done; }
    char side[4096];
    snprintf(side, sizeof side, "%s.faults", out);
    struct sidecar sc;
    if ((rc = sidecar_open(&sc, faults_path ? faults_path : side))) goto done;
    fprintf(sc.f, "kind\tep\tframe\tpacket\tseq\trecord\turb\tdetail\n");
    struct cap_writer *w;
    rc = cap_pcap_create_ex(out, 0, force ? 0 : CAP_PCAP_NO_CLOBBER, &w);
    struct cap_synth_report rep;
    if (!rc) {
        rc = cap_synth_hotplug_run(&cfg, &plan, cap_frame_seq_source, seqs, w, on_fault, &sc, &rep);
        if (rc) cap_pcap_discard(w);
        else rc = cap_pcap_finish(w);
    }
    int rc3 = sidecar_close(&sc, !rc);
    if (!rc) rc = rc3;
    if (!rc)
        printf("%s: %llu records; depth %u frames (%llu packets, %llu lost), video %u frames (%llu packets, %llu lost); "
               "%llu faults%s", out, (unsigned long long)rep.records, rep.s[0].frames_done,
               (unsigned long long)rep.s[0].data_packets, (unsigned long long)rep.s[0].lost, rep.s[1].frames_done,
               (unsigned long long)rep.s[1].data_packets, (unsigned long long)rep.s[1].lost,
               (unsigned long long)rep.faults, rep.unplugged ? ", device unplugged" : "");
    if (!rc) printf(rep.replugs ? "; %u hot-plug cycles\n" : "\n", rep.replugs);
done:
    cap_frame_seq_close(seqs[0]);
    cap_frame_seq_close(seqs[1]);
    return bad_opt ? 2 : rc ? 1 : 0;
}
