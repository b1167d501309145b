/* client/enliven/enliven.c — mocap-enliven: region-2 profile -> band-limited Perlin noise for avatars.
 *   profile FILE | --endpoint EP --stream S   (enliven_profile.c)
 *   generate: rotation offsets (degrees) per class or per skeleton joint, NDJSON or ZeroMQ PUB
 *   apply: add the noise to every mapped joint's rotation of a BVH/HTR for the whole clip
 * One dsp_perlin_band per joint (3 axes), seeded by (--seed, joint name): the same joint gets the
 * same noise whatever else the skeleton holds. Exit status: 0 ok, 1 runtime error, 2 usage.
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>
#include <zmq.h>

#include "config.h"
#include "client/enliven/enliven.h"
#include "dsp/perlin.h"
#include "formats/anim.h"

typedef struct channel {
	const char *key;                /* borrowed: class or joint name */
	size_t joint;                   /* fmt_anim joint (apply / --skeleton) */
	const dsp_profile_entry *e;     /* borrowed from the profile */
	dsp_perlin_band *g;
} channel;

typedef struct gen_opts {
	const char *profile, *skeleton, *publish, *output;
	double rate, duration;
	uint64_t seed;
	int order;
	int hips_only;
} gen_opts;

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: " PROG " profile FILE [--config FILE] [--units mm|cm|m|in] [-o profile.json]\n"
		"       " PROG " profile --endpoint EP --stream S [--publish-endpoint EP] [--listen S]\n"
		"                      [--server-key FILE --key FILE] [-o profile.json]\n"
		"       " PROG " generate [--profile P] [--skeleton FILE] --rate HZ --duration S\n"
		"                      [--seed N] [--bandpass N] [--publish EP | -o OUT]\n"
		"       " PROG " apply IN.bvh|IN.htr|IN.gtr [--profile P] -o OUT [--hips-only] [--seed N]\n"
		"                      [--bandpass N]\n\n"
		"Region-2 (\"enlivening\") micro-motion for avatars, DESIGN.md section 1.\n"
		"  profile    per joint class: region-2 RMS in mm of a recording (or of a live stream:\n"
		"             the daemon's profile call on EP, lever arms from frame.<S> on the publish\n"
		"             endpoint, default tcp://127.0.0.1:5571, for --listen seconds, default 2),\n"
		"             converted to degrees by theta = d / r (r = segment length); JSON to -o or\n"
		"             stdout, and a table beside the seed's values on stderr\n"
		"  generate   rotation offsets in degrees, one NDJSON line per sample:\n"
		"             {\"t\":..,\"joints\":{\"wrist\":[rx,ry,rz],...}} (keys: the profile's classes,\n"
		"             or the skeleton's joint names); --publish EP: a ZeroMQ PUB stream of the same\n"
		"             messages, paced in real time\n"
		"  apply      the same animation with the noise added to every mapped joint's rotation,\n"
		"             all the clip long; --hips-only: one generator on the hips\n"
		"  --profile P    profile JSON (default: the seed's table, band [fc, 12 Hz])\n"
		"  --seed N       noise seed (default 1): same seed, same output\n"
		"  --bandpass N   Butterworth band-pass order shaping the noise (0 = none, default 2)\n"
		"  --server-key FILE, --key FILE   profile --endpoint: CURVE, as mocap-ctl (--help)\n"
		"A band edge at or above 0.45 x rate is lowered to 0.45 x rate (said once on stderr).\n"
		"Exit status: 0 ok, 1 runtime error, 2 usage error.\n");
}

static uint64_t name_hash(const char *s)
{
	uint64_t h = 1469598103934665603ull;
	for (; *s; s++)
		h = (h ^ (unsigned char)*s) * 1099511628211ull;
	return h;
}

/* Make the generator of one channel; 0, 1 on error (printed), 3 = skipped (band above Nyquist). */
static int channel_init(channel *c, const gen_opts *o, double rate, int *warned)
{
	dsp_perlin_band_config pc = {
		.fs = rate, .f_lo = c->e->band_lo_hz, .f_hi = c->e->band_hi_hz,
		.rms = isfinite(c->e->rms_deg) ? c->e->rms_deg : 0.0,
		.bandpass_order = o->order, .seed = o->seed ^ name_hash(c->key),
	};
	/* Peaks of the band noise reach ~4.3 x RMS within a minute; the soft limiter keeps every
	 * offset below 4 x the profile value (few samples are above 3 x, so the RMS is kept). */
	pc.limit = 4.0 * pc.rms;
	if (pc.f_hi > 0.45 * rate) {
		if (!*warned)
			fprintf(stderr, PROG ": note: rate %g Hz: band edges lowered to %g Hz\n", rate,
				0.45 * rate);
		*warned = 1;
		pc.f_hi = 0.45 * rate;
	}
	if (pc.f_lo >= pc.f_hi) {
		fprintf(stderr, PROG ": note: %s: band %g..%g Hz is above the rate's limit, not noised\n",
			c->key, c->e->band_lo_hz, c->e->band_hi_hz);
		return 3;
	}
	char err[256];
	c->g = dsp_perlin_band_create(&pc, err, sizeof err);
	if (!c->g) {
		fprintf(stderr, PROG ": %s: %s\n", c->key, err);
		return 1;
	}
	return 0;
}

/* Channels for the joints of a skeleton whose class the profile has. */
static size_t skeleton_channels(const fmt_anim *a, const enliven_profile *p, channel *ch,
				int hips_only)
{
	dsp_class_table t;
	dsp_class_table_defaults(&t);
	size_t n = 0;
	for (size_t j = 0; j < a->n_joints; j++) {
		const fmt_anim_joint *jt = &a->joints[j];
		if (jt->is_end || (jt->rot[0] < 0 && jt->rot[1] < 0 && jt->rot[2] < 0))
			continue;
		int ci = dsp_class_table_match(&t, jt->name, NULL);
		const dsp_profile_entry *e = ci >= 0 ? enliven_profile_find(p, t.cls[ci].name) : NULL;
		if (hips_only && (!e || strcasecmp(e->cls, "hips") != 0))
			continue;
		if (!e)
			continue;
		ch[n++] = (channel){ .key = jt->name, .joint = j, .e = e };
		if (hips_only)
			break;
	}
	return n;
}

static int parse_common(int argc, char **argv, gen_opts *o)
{
	enum { O_PROFILE = 256, O_SKEL, O_RATE, O_DUR, O_SEED, O_PUB, O_BP, O_HIPS };
	static const struct option lo[] = {
		{ "profile", required_argument, 0, O_PROFILE },
		{ "skeleton", required_argument, 0, O_SKEL },
		{ "rate", required_argument, 0, O_RATE },
		{ "duration", required_argument, 0, O_DUR },
		{ "seed", required_argument, 0, O_SEED },
		{ "publish", required_argument, 0, O_PUB },
		{ "bandpass", required_argument, 0, O_BP },
		{ "hips-only", no_argument, 0, O_HIPS },
		{ "output", required_argument, 0, 'o' },
		{ 0, 0, 0, 0 },
	};
	int c;
	double v;
	optind = 1;
	while ((c = getopt_long(argc, argv, ":o:", lo, NULL)) != -1) {
		switch (c) {
		case O_PROFILE: o->profile = optarg; break;
		case O_SKEL: o->skeleton = optarg; break;
		case O_PUB: o->publish = optarg; break;
		case 'o': o->output = optarg; break;
		case O_HIPS: o->hips_only = 1; break;
		case O_RATE:
			if (enliven_parse_double(optarg, &o->rate) < 0 || !(o->rate > 0) || o->rate > 1e5) {
				fprintf(stderr, PROG ": --rate: expected Hz in (0, 1e5], got '%s'\n", optarg);
				return 2;
			}
			break;
		case O_DUR:
			if (enliven_parse_double(optarg, &o->duration) < 0 || !(o->duration > 0)) {
				fprintf(stderr, PROG ": --duration: expected seconds > 0, got '%s'\n", optarg);
				return 2;
			}
			break;
		case O_SEED:
			if (enliven_parse_double(optarg, &v) < 0 || v < 0 || v != floor(v) || v > 9e15) {
				fprintf(stderr, PROG ": --seed: expected an integer >= 0, got '%s'\n", optarg);
				return 2;
			}
			o->seed = (uint64_t)v;
			break;
		case O_BP:
			if (enliven_parse_double(optarg, &v) < 0 || v < 0 || v > 8 || v != floor(v)) {
				fprintf(stderr, PROG ": --bandpass: expected an order 0..8, got '%s'\n", optarg);
				return 2;
			}
			o->order = (int)v;
			break;
		case ':':
			fprintf(stderr, PROG ": option '%s' needs a value (try --help)\n", argv[optind - 1]);
			return 2;
		default:
			fprintf(stderr, PROG ": unknown option '%s' (try --help)\n", argv[optind - 1]);
			return 2;
		}
	}
	return 0;
}

static int load_profile(const gen_opts *o, enliven_profile *p)
{
	if (!o->profile) {
		enliven_profile_default(p);
		return 0;
	}
	return enliven_profile_load(p, o->profile);
}

static void sleep_until(double t)
{
	struct timespec now;
	clock_gettime(CLOCK_MONOTONIC, &now);
	double d = t - ((double)now.tv_sec + 1e-9 * (double)now.tv_nsec);
	if (d > 0) {
		struct timespec ts = { (time_t)d, (long)((d - floor(d)) * 1e9) };
		nanosleep(&ts, NULL);
	}
}

static int cmd_generate(int argc, char **argv)
{
	gen_opts o = { .seed = 1, .order = 2 };
	int rc = parse_common(argc, argv, &o);
	if (rc)
		return rc;
	if (optind != argc || !(o.rate > 0) || !(o.duration > 0) || o.hips_only ||
	    (o.publish && o.output)) {
		fprintf(stderr, PROG ": generate needs --rate and --duration, takes no FILE or "
			"--hips-only, and one of --publish / -o (try --help)\n");
		return 2;
	}
	double nf = round(o.duration * o.rate);
	if (nf < 1 || nf > 1e10) {
		fprintf(stderr, PROG ": --duration x --rate must give 1 .. 1e10 samples\n");
		return 2;
	}
	enliven_profile p;
	if (load_profile(&o, &p))
		return 1;
	fmt_anim *a = NULL;
	channel ch[FMT_ANIM_MAX_CH > DSP_CLASS_MAX ? FMT_ANIM_MAX_CH : DSP_CLASS_MAX];
	channel *chs = ch;
	size_t n = 0;
	void *ctx = NULL, *pub = NULL;
	FILE *out = stdout;
	fmt_error err = { "" };
	rc = 1;
	if (o.skeleton) {
		a = fmt_anim_load(o.skeleton, FMT_AUTO, &err);
		if (!a) {
			fprintf(stderr, PROG ": %s\n", err.msg);
			return 1;
		}
		chs = calloc(a->n_joints + 1, sizeof *chs);
		if (!chs) {
			fprintf(stderr, PROG ": out of memory\n");
			goto done;
		}
		n = skeleton_channels(a, &p, chs, 0);
	} else {
		for (size_t i = 0; i < p.n; i++)
			ch[n++] = (channel){ .key = p.e[i].cls, .e = &p.e[i] };
	}
	int warned = 0;
	size_t m = 0;
	for (size_t i = 0; i < n; i++) {
		int r = channel_init(&chs[i], &o, o.rate, &warned);
		if (r == 1)
			goto done;
		if (r == 0)
			chs[m++] = chs[i];
	}
	n = m;
	if (o.publish) {
		ctx = zmq_ctx_new();
		pub = ctx ? zmq_socket(ctx, ZMQ_PUB) : NULL;
		if (!pub || zmq_bind(pub, o.publish) < 0) {
			fprintf(stderr, PROG ": --publish %s: %s\n", o.publish, zmq_strerror(zmq_errno()));
			goto done;
		}
	} else if (o.output && !(out = fopen(o.output, "w"))) {
		fprintf(stderr, PROG ": %s: %s\n", o.output, strerror(errno));
		goto done;
	}
	char *line = NULL;
	size_t cap = 0;
	FILE *mem = NULL;
	struct timespec t0;
	clock_gettime(CLOCK_MONOTONIC, &t0);
	double start = (double)t0.tv_sec + 1e-9 * (double)t0.tv_nsec + (pub ? 0.3 : 0.0);
	for (uint64_t s = 0; s < (uint64_t)nf; s++) {
		double t = (double)s / o.rate;
		FILE *f = out;
		if (pub) {
			free(line);     /* open_memstream allocates a new buffer each time */
			line = NULL;
			mem = open_memstream(&line, &cap);
			if (!mem)
				goto done;
			f = mem;
		}
		fprintf(f, "{\"t\":%.10g,\"joints\":{", t);
		for (size_t i = 0; i < n; i++) {
			double v[3];
			dsp_perlin_band_next(chs[i].g, v);
			fprintf(f, "%s\"%s\":[%.6e,%.6e,%.6e]", i ? "," : "", chs[i].key, v[0], v[1], v[2]);
		}
		fputs("}}", f);
		if (pub) {
			fclose(mem);
			sleep_until(start + t);
			zmq_send(pub, line, strlen(line), 0);
		} else {
			fputc('\n', f);
		}
	}
	free(line);
	if (!pub && (fflush(out) != 0 || ferror(out))) {
		fprintf(stderr, PROG ": writing output: %s\n", strerror(errno ? errno : EIO));
		goto done;
	}
	rc = 0;
done:
	for (size_t i = 0; i < n; i++)
		dsp_perlin_band_destroy(&chs[i].g);
	if (chs != ch)
		free(chs);
	fmt_anim_destroy(&a);
	if (out && out != stdout && fclose(out) != 0 && rc == 0)
		rc = 1;
	if (pub) {
		int linger = 1000;
		zmq_setsockopt(pub, ZMQ_LINGER, &linger, sizeof linger);
		zmq_close(pub);
	}
	if (ctx)
		zmq_ctx_term(ctx);
	return rc;
}

static int cmd_apply(int argc, char **argv)
{
	gen_opts o = { .seed = 1, .order = 2 };
	int rc = parse_common(argc, argv, &o);
	if (rc)
		return rc;
	if (optind + 1 != argc || !o.output || o.publish || o.skeleton || o.rate > 0 ||
	    o.duration > 0) {
		fprintf(stderr, PROG ": apply takes one IN file, -o OUT, and no --publish, --skeleton, "
			"--rate or --duration (try --help)\n");
		return 2;
	}
	enliven_profile p;
	if (load_profile(&o, &p))
		return 1;
	fmt_error err = { "" };
	fmt_anim *a = fmt_anim_load(argv[optind], FMT_AUTO, &err);
	if (!a) {
		fprintf(stderr, PROG ": %s\n", err.msg);
		return 1;
	}
	channel *ch = calloc(a->n_joints + 1, sizeof *ch);
	size_t n = 0;
	rc = 1;
	if (!ch) {
		fprintf(stderr, PROG ": out of memory\n");
		goto done;
	}
	n = skeleton_channels(a, &p, ch, o.hips_only);
	if (o.hips_only && n == 0) {
		fprintf(stderr, PROG ": %s: --hips-only: no joint of class hips (or no hips entry in "
			"the profile)\n", argv[optind]);
		goto done;
	}
	int warned = 0;
	size_t m = 0;
	for (size_t i = 0; i < n; i++) {
		int r = channel_init(&ch[i], &o, a->rate, &warned);
		if (r == 1)
			goto done;
		if (r == 0)
			ch[m++] = ch[i];
	}
	n = m;
	for (size_t f = 0; f < a->n_frames; f++)
		for (size_t i = 0; i < n; i++) {
			double v[3];
			dsp_perlin_band_next(ch[i].g, v);
			fmt_anim_add_rotation(a, f, ch[i].joint, v);
		}
	if (fmt_anim_save(a, o.output, &err) < 0) {
		fprintf(stderr, PROG ": %s\n", err.msg);
		goto done;
	}
	fprintf(stderr, PROG ": %s: %zu of %zu joints enlivened over %zu frames -> %s\n",
		argv[optind], n, a->n_joints, a->n_frames, o.output);
	rc = 0;
done:
	for (size_t i = 0; ch && i < n; i++)
		dsp_perlin_band_destroy(&ch[i].g);
	free(ch);
	fmt_anim_destroy(&a);
	return rc;
}

int main(int argc, char **argv)
{
	if (argc < 2) {
		usage(stderr);
		return 2;
	}
	const char *cmd = argv[1];
	if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0) {
		usage(stdout);
		return 0;
	}
	if (strcmp(cmd, "--version") == 0 || strcmp(cmd, "-V") == 0) {
		printf(PROG " " MOCAPD_VERSION "\n");
		return 0;
	}
	for (int i = 2; i < argc; i++)
		if (strcmp(argv[i], "--help") == 0) {
			usage(stdout);
			return 0;
		}
	if (strcmp(cmd, "profile") == 0)
		return enliven_cmd_profile(argc - 1, argv + 1);
	if (strcmp(cmd, "generate") == 0)
		return cmd_generate(argc - 1, argv + 1);
	if (strcmp(cmd, "apply") == 0)
		return cmd_apply(argc - 1, argv + 1);
	fprintf(stderr, PROG ": unknown command '%s' (profile, generate, apply; try --help)\n", cmd);
	return 2;
}
