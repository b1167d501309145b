/* client/synth/synth.c — mocap-synth: write a synthetic signing recording (marker CSV or HTR) whose
 * region-1 gestures, region-2 tremor and region-3 sensor noise are known exactly (--truth).
 *
 * Skeleton and gestures: synth_skel.c; tremor, noise, holes and writers: synth_gen.c, synth_out.c.
 * Exit status: 0 ok, 1 runtime error, 2 usage error.
 */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "client/synth/synth_gen.h"
#include "client/synth/synth_out.h"
#include "client/synth/synth_skel.h"

#define PROG "mocap-synth"

static void usage(FILE *out)
{
	fprintf(out,
		"Usage: " PROG " [OPTION]...\n"
		"Write a synthetic motion-capture recording of a signer (marker CSV or HTR).\n\n"
		"  --rate HZ        frame rate (default 120)\n"
		"  --duration S     length in seconds (default 60); frames = round(S * HZ)\n"
		"  --markers N      number of markers (default %zu: the upper-body skeleton; more adds\n"
		"                   finger joints, then Vicon-style surface markers; fewer keeps the first N)\n"
		"  --seed N         random seed (default 1); same seed, same bytes\n"
		"  --gaps           punch occlusion holes (short ones in a few markers, one of 1 s)\n"
		"  --still          rest pose: no gestures, only tremor and sensor noise\n"
		"  --format FMT     csv (default) or htr (segment origins only, no --gaps)\n"
		"  --truth FILE     write what was put in region 2 and 3, per marker, as JSON\n"
		"  -o, --output FILE  output file (default: standard output)\n"
		"  --help, --version\n\n"
		"Region 2 (tremor, per axis RMS = strength(rad) x lever arm, on bins of a 4-s window) and\n"
		"region 3 (0.1 mm RMS per axis, 13 Hz .. 0.95 fs/2) are sums of sinusoids added to the\n"
		"forward-kinematics positions; in HTR they are carried by the segment translations, so the\n"
		"HTR's segment origins equal the CSV positions.\n",
		synth_skel_default_count());
}

static int usage_error(const char *opt, const char *what, const char *got)
{
	if (got)
		fprintf(stderr, PROG ": %s: %s, got '%s'\n", opt, what, got);
	else
		fprintf(stderr, PROG ": %s: %s\n", opt, what);
	fprintf(stderr, "Try '" PROG " --help'.\n");
	return 2;
}

static int parse_double(const char *s, double *out)
{
	char *end;
	errno = 0;
	double v = strtod(s, &end);
	if (end == s || *end || errno || !isfinite(v))
		return -EINVAL;
	*out = v;
	return 0;
}

static int parse_u64(const char *s, uint64_t *out)
{
	char *end;
	errno = 0;
	if (*s == '-' || *s == '+' || *s == ' ' || !*s)
		return -EINVAL;
	unsigned long long v = strtoull(s, &end, 10);
	if (*end || errno)
		return -EINVAL;
	*out = v;
	return 0;
}

enum { OPT_RATE = 256, OPT_DURATION, OPT_MARKERS, OPT_SEED, OPT_GAPS, OPT_STILL, OPT_FORMAT,
       OPT_TRUTH, OPT_HELP, OPT_VERSION };

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "rate", required_argument, NULL, OPT_RATE },
		{ "duration", required_argument, NULL, OPT_DURATION },
		{ "markers", required_argument, NULL, OPT_MARKERS },
		{ "seed", required_argument, NULL, OPT_SEED },
		{ "gaps", no_argument, NULL, OPT_GAPS },
		{ "still", no_argument, NULL, OPT_STILL },
		{ "format", required_argument, NULL, OPT_FORMAT },
		{ "truth", required_argument, NULL, OPT_TRUTH },
		{ "output", required_argument, NULL, 'o' },
		{ "help", no_argument, NULL, OPT_HELP },
		{ "version", no_argument, NULL, OPT_VERSION },
		{ NULL, 0, NULL, 0 },
	};
	double rate = 120, duration = 60;
	uint64_t markers = 0, seed = 1;
	int gaps = 0, still = 0, htr = 0;
	const char *truth = NULL, *output = NULL;

	opterr = 0;
	int c;
	while ((c = getopt_long(argc, argv, ":o:", longopts, NULL)) != -1) {
		switch (c) {
		case OPT_RATE:
			if (parse_double(optarg, &rate) || !(rate > 0) || rate > 100000)
				return usage_error("--rate", "expected a number > 0 (at most 100000)", optarg);
			break;
		case OPT_DURATION:
			if (parse_double(optarg, &duration) || !(duration > 0))
				return usage_error("--duration", "expected a number of seconds > 0", optarg);
			break;
		case OPT_MARKERS:
			if (parse_u64(optarg, &markers) || markers < 1 || markers > SYNTH_MAX_MARKERS) {
				char what[64];
				snprintf(what, sizeof what, "expected an integer from 1 to %d", SYNTH_MAX_MARKERS);
				return usage_error("--markers", what, optarg);
			}
			break;
		case OPT_SEED:
			if (parse_u64(optarg, &seed))
				return usage_error("--seed", "expected a non-negative integer", optarg);
			break;
		case OPT_GAPS:
			gaps = 1;
			break;
		case OPT_STILL:
			still = 1;
			break;
		case OPT_FORMAT:
			if (strcmp(optarg, "csv") == 0)
				htr = 0;
			else if (strcmp(optarg, "htr") == 0)
				htr = 1;
			else
				return usage_error("--format", "expected csv or htr", optarg);
			break;
		case OPT_TRUTH:
			truth = optarg;
			break;
		case 'o':
			output = optarg;
			break;
		case OPT_HELP:
			usage(stdout);
			return 0;
		case OPT_VERSION:
			printf(PROG " " MOCAPD_VERSION "\n");
			return 0;
		case ':':
			return usage_error(argv[optind - 1], "missing argument", NULL);
		default:
			return usage_error(argv[optind - 1], "unknown option", NULL);
		}
	}
	if (optind < argc)
		return usage_error(argv[optind], "unexpected argument (this tool reads no files)", NULL);
	if (htr && gaps)
		return usage_error("--gaps", "not available with --format htr (HTR has no missing samples)",
				   NULL);
	double nf = round(duration * rate);
	if (nf < 1 || nf > 1e9)
		return usage_error("--duration", "duration * rate must give 1 to 1e9 frames", NULL);

	synth_options opt = { .rate = rate, .frames = (uint64_t)nf, .seed = seed, .gaps = gaps,
			      .still = still };
	int rc = 1;
	FILE *out = NULL, *tf = NULL;
	synth_skel *skel = synth_skel_create((size_t)markers, seed);
	synth_gen *gen = skel ? synth_gen_create(skel, &opt) : NULL;
	if (!gen) {
		fprintf(stderr, PROG ": out of memory\n");
		goto done;
	}
	if (output) {
		out = fopen(output, "w");
		if (!out) {
			fprintf(stderr, PROG ": %s: %s\n", output, strerror(errno));
			goto done;
		}
	} else {
		out = stdout;
	}
	static char obuf[1 << 16];
	setvbuf(out, obuf, _IOFBF, sizeof obuf);
	int err = htr ? synth_write_htr(gen, out) : synth_write_csv(gen, out);
	if (!err && fflush(out) != 0)
		err = -errno;
	if (err) {
		fprintf(stderr, PROG ": %s: %s\n", output ? output : "standard output", strerror(-err));
		goto done;
	}
	if (truth) {
		tf = fopen(truth, "w");
		if (!tf) {
			fprintf(stderr, PROG ": %s: %s\n", truth, strerror(errno));
			goto done;
		}
		err = synth_write_truth(gen, tf);
		if (fclose(tf) != 0 && !err)
			err = -errno;
		tf = NULL;
		if (err) {
			fprintf(stderr, PROG ": %s: %s\n", truth, strerror(-err));
			goto done;
		}
	}
	rc = 0;
done:
	if (out && out != stdout && fclose(out) != 0 && rc == 0) {
		fprintf(stderr, PROG ": %s: %s\n", output, strerror(errno));
		rc = 1;
	}
	synth_gen_destroy(&gen);
	synth_skel_destroy(&skel);
	return rc;
}
