/* client/clean/clean.c — mocap-clean: the mocapd engine offline, no network.
 * Reads each input (marker CSV and the other formats/ readers), runs one engine per file with the
 * shared config, and writes the daemon's messages as NDJSON, or one CSV row per frame of a tier.
 * Inputs are validated completely before anything is written to stdout, and -o files are written
 * to a temporary name and renamed at the end, so an error never leaves partial output behind.
 */
#include <ctype.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "client/clean/clean_corpus.h"
#include "client/clean/clean_out.h"
#include "client/clean/clean_report.h"
#include "client/clean/clean_suggest.h"
#include "client/clean/clean_summary.h"
#include "client/common/cli.h"
#include "client/common/cli_readahead.h"
#include "config.h"
#include "dsp/engine.h"
#include "formats/outfile.h"
#include "formats/reader.h"
#include "proto/config.h"

#define PROG "mocap-clean"

typedef struct opts {
	const char *config;
	const char *out;
	const char *stream;
	clean_mode mode;
	dsp_tier tier;
	bool summary;
	bool quiet;
	fmt_format format;
	double rate;
	const char **spectrum;   /* marker names, or "all" */
	size_t n_spectrum;
	bool eaf, elan_raw;
	const char *report;      /* --report OUT.html */
	int method;              /* --method: a dsp_method, or -1 = the config's filter.method */
	const char *units;       /* --units: unit of files that declare none */
	bool speed;              /* --speed: C3D speed points */
	bool dejitter;           /* --dejitter: XDF time stamps */
	bool suggest;            /* --suggest-cutoffs */
	const char *config_out;  /* --config-out FILE */
	/* a corpus at once (clean_corpus.h) */
	int jobs;                /* --jobs N, 0 = the CPUs */
	bool force;              /* --force */
	const char *manifest;    /* --manifest FILE */
	int shard_k, shard_n;    /* --shard K/N, shard_n 0 = none */
	bool merge;              /* --merge-summaries */
	proto_config *cfg;       /* the loaded config, for the corpus's per-file cleaner */
} opts;

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: " PROG " FILE... [--config FILE] [--ndjson | --csv | --elan] [--tier live|settled]\n"
		"                   [-o OUT] [--stream NAME] [--format F] [--rate HZ]\n"
		"                   [--spectrum MARKER|all]... [--eaf] [--elan-raw] [--summary] [--quiet]\n"
		"                   [--method iir|fft]\n"
		"                   [--to c3d|trc|csv] [--speed] [--units mm|cm|m|in] [--dejitter]\n"
		"       " PROG " --report OUT.html FILE [--config FILE] [--stream NAME] [--format F] [--rate HZ]\n"
		"       " PROG " --suggest-cutoffs FILE... [--config FILE] [--config-out FILE] [--ndjson]\n"
		"       " PROG " DIR_OR_FILE... -o OUTDIR [--jobs N] [--force] [--manifest FILE]\n"
		"                   [--shard K/N] [--ndjson | --csv | --to c3d|trc] [reading options]\n"
		"       " PROG " --merge-summaries OUTDIR_OR_CSV... [-o OUT.csv]\n"
		"\n"
		"Clean motion-capture recordings with the same engine as mocapd, offline.\n"
		"\n"
		"  --ndjson            the daemon's messages, one {\"topic\":..,\"msg\":..} per line (default)\n"
		"  --csv               one row per frame: time, then per marker x,y,z,speed,accel\n"
		"  --elan              for ELAN: -o DIR (made if missing) receives NAME.csv (time, then per marker x, y, z,\n"
		"                      speed, change of speed) and NAME_tsconf.xml, per input\n"
		"  --eaf               with --elan: also NAME.eaf, a minimal ELAN file linking both\n"
		"  --elan-raw          with --elan: raw speed and change of speed columns beside the clean\n"
		"  --to F              write the tier as a marker file: c3d (float, residual 0 measured,\n"
		"                      1 gap-filled, -1 missing; a C3D input's other groups, analog data\n"
		"                      and events pass through), trc (OpenSim layout, input's units) or\n"
		"                      csv (= --csv); -o OUT.c3d / OUT.trc choose it by extension\n"
		"  --speed             with c3d: a point <marker>_speed per marker (X speed mm/s,\n"
		"                      Y change of speed mm/s^2); TRC has no room for it\n"
		"  --units U           unit of inputs that declare none (BVH, CSV, XDF without <unit>):\n"
		"                      mm (default), cm, m or in\n"
		"  --dejitter          XDF: fit regular streams' time stamps to a line (pyxdf's dejitter)\n"
		"  --report OUT.html   one self-contained HTML page with the dashboard's panels for the\n"
		"                      whole file (any marker chosen in the page; opens from disk)\n"
		"  --tier T            tier for --csv/--elan: settled (zero-phase, default) or live\n"
		"  --method M          settled tier: iir (zero-phase Butterworth, default) or fft (the\n"
		"                      seed paper's: each whole gap-free run's spectrum times the\n"
		"                      Butterworth amplitude response; overrides filter.method)\n"
		"  -o, --output OUT    output file (default stdout); with several inputs and --csv, a\n"
		"                      directory (made if missing) that receives NAME.csv per input\n"
		"  --config FILE       the mocapd config file (filters, classes, windows, gaps)\n"
		"  --stream NAME       stream name (one input only; default: the file name); for XDF\n"
		"                      also the LSL stream to read when the file has several\n"
		"  --format F          input format: csv, htr, gtr, bvh, trc, c3d, xdf (default: detect)\n"
		"  --rate HZ           frame rate, overriding the file's\n"
		"  --spectrum M        also emit spectrum rows of marker M (repeatable; 'all')\n"
		"  --suggest-cutoffs   residual analysis (Winter): print per marker and per class the\n"
		"                      cut-off the data suggest, the noise RMS and the power below it\n"
		"                      (with --ndjson: one JSON object per input); no cleaning\n"
		"  --config-out FILE   with --suggest-cutoffs: write the config (--config or defaults)\n"
		"                      with the suggested class and marker cut-offs\n"
		);
	fprintf(f,
		"  --jobs N            corpus mode: clean N files at a time (default: the CPUs)\n"
		"  --force             corpus mode: redo outputs that are newer than input and config\n"
		"  --manifest FILE     corpus mode: the inputs, one path a line\n"
		"  --shard K/N         corpus mode: only shard K (0..N-1) of the sorted list: file i\n"
		"                      when i mod N = K (one Slurm array task)\n"
		"                      A directory among the inputs, or any of these four options,\n"
		"                      makes -o a directory: each input's output at its path relative\n"
		"                      to its directory argument, OUTDIR/mocap-clean-summary.csv lists them\n"
		"  --merge-summaries   merge the shard summaries of OUTDIRs (or CSV files) into one\n"
		"  --summary           print per-class RMS of the three regions and the deviation\n"
		"                      of the cleaned positions on stderr\n"
		"  -q, --quiet         no progress display\n"
		"  -h, --help          this help;  -V, --version  the version\n"
		"\n"
		"Exit status: 0 ok, 1 bad input or runtime error, 2 usage error.\n");
}

#define usage_error(...) cli_usage_error(PROG, __VA_ARGS__)

/* The reader of one input with the tool's reading options; NULL after printing why. */
static fmt_reader *open_input(const char *path, const opts *o)
{
	fmt_error err = { "" };
	fmt_options fo = { .rate = o->rate, .units = o->units, .stream = o->stream,
			   .dejitter = o->dejitter };
	fmt_reader *r = fmt_reader_open(path, o->format, &fo, &err);
	if (!r)
		fprintf(stderr, PROG ": %s\n", err.msg);
	return r;
}

/* Read every frame once without processing: all errors surface before output starts. */
static int validate(const char *path, const opts *o)
{
	fmt_error err = { "" };
	fmt_reader *r = open_input(path, o);
	if (!r)
		return 1;
	const fmt_info *in = fmt_reader_info(r);
	double *pos = malloc((in->n_markers ? in->n_markers : 1) * 3 * sizeof(double));
	int rc = 0, k;
	double t;
	while (pos && (k = fmt_reader_next(r, pos, &t, &err)) > 0)
		;
	if (!pos) {
		fprintf(stderr, PROG ": %s: out of memory\n", path);
		rc = 1;
	} else if (k < 0) {
		fprintf(stderr, PROG ": %s\n", err.msg);
		rc = 1;
	}
	free(pos);
	fmt_reader_destroy(&r);
	return rc;
}

/* The engine's sink with the "filled" events counted on the way (the corpus summary's gaps). */
typedef struct counting_sink {
	dsp_engine_sink inner;
	uint64_t filled;
} counting_sink;

static void counting_event(void *ud, const dsp_event_out *ev)
{
	counting_sink *c = ud;
	if (ev->kind == DSP_EVENT_FILLED)
		c->filled++;
	if (c->inner.event)
		c->inner.event(c->inner.ud, ev);
}

static void counting_frame(void *ud, const dsp_frame_out *f)
{
	counting_sink *c = ud;
	if (c->inner.frame)
		c->inner.frame(c->inner.ud, f);
}

static void counting_bands(void *ud, const dsp_bands_out *b)
{
	counting_sink *c = ud;
	if (c->inner.bands)
		c->inner.bands(c->inner.ud, b);
}

static void counting_spectrum(void *ud, const dsp_spectrum_out *sp)
{
	counting_sink *c = ud;
	if (c->inner.spectrum)
		c->inner.spectrum(c->inner.ud, sp);
}

/* st: counts for the corpus summary and its progress ticks, or NULL. */
static int clean_one(const char *path, const char *stream, const opts *o,
		     const proto_config *cfg, FILE *out, clean_file_stats *st)
{
	fmt_error err = { "" };
	fmt_reader *r = open_input(path, o);
	if (!r)
		return 1;
	const fmt_info *in = fmt_reader_info(r);
	int rc = 1;
	char eerr[512] = "";
	clean_out *co = clean_out_create(out, o->mode, stream, o->tier, o->summary);
	if (co && o->mode == CLEAN_ELAN)
		clean_out_elan(co, o->out, o->eaf, o->elan_raw);
	if (co && (o->mode == CLEAN_C3D || o->mode == CLEAN_TRC))
		clean_out_markers(co, in->format == FMT_C3D ? path : NULL, in->units,
				  o->out ? o->out : "stdout.trc", o->speed);
	dsp_engine *e = NULL;
	cli_readahead *ra = NULL;
	if (!co) {
		fprintf(stderr, PROG ": %s: out of memory\n", path);
		goto done;
	}
	counting_sink cs = { .inner = clean_out_sink(co) };
	dsp_engine_sink sink = cs.inner;
	if (st) {
		sink = (dsp_engine_sink){ .ud = &cs, .frame = counting_frame, .bands = counting_bands,
					  .spectrum = counting_spectrum, .event = counting_event };
		st->markers = in->n_markers;
	}
	e = dsp_engine_create(in->rate, in->n_markers, in->names, NULL, &cfg->engine, &sink, eerr,
			      sizeof(eerr));
	if (!e) {
		fprintf(stderr, PROG ": %s: %s\n", path, eerr);
		goto done;
	}
	for (size_t i = 0; i < o->n_spectrum; i++) {
		int all = strcmp(o->spectrum[i], "all") == 0, found = 0;
		for (size_t m = 0; m < in->n_markers; m++)
			if (all || strcmp(in->names[m], o->spectrum[i]) == 0) {
				dsp_engine_want_spectrum(e, m, true);
				found = 1;
			}
		if (!found) {
			fprintf(stderr, PROG ": %s: --spectrum: no marker '%s'\n", path, o->spectrum[i]);
			goto done;
		}
	}
	if (clean_out_begin(co, e, "mm") < 0) {
		/* the C3D/TRC writers have said why already */
		if (o->mode != CLEAN_C3D && o->mode != CLEAN_TRC)
			fprintf(stderr, PROG ": %s: cannot write output\n", path);
		goto done;
	}
	int progress = !o->quiet && isatty(2) && in->n_frames > 0;
	double last = cli_now();
	uint64_t seq = 0;
	double t;
	int k;
	const double *fp;
	if (cli_readahead_create(&ra, r, 1) < 0) {
		fprintf(stderr, PROG ": %s: out of memory\n", path);
		goto done;
	}
	while ((k = cli_readahead_next(ra, &fp, &t, &err)) > 0) {
		char uw[300];
		if (seq == 0 && fmt_units_check(in, fp, uw, sizeof(uw)))
			fprintf(stderr, PROG ": warning: %s: %s\n", path, uw);
		int pr = dsp_engine_push(e, seq, t, fp);
		if (pr == -ENOMEM || pr == -ERANGE) {
			fprintf(stderr, PROG ": %s: frame %llu: fft settled tier: %s\n", path,
				(unsigned long long)seq,
				pr == -ENOMEM ? "out of memory" : "a run's values overflow (not finite)");
			goto done;
		}
		if (pr < 0) {
			fprintf(stderr, PROG ": %s: frame %llu rejected: %s\n", path,
				(unsigned long long)seq, strerror(-pr));
			goto done;
		}
		seq++;
		if (st && (seq & 255) == 0 && st->tick)
			st->tick(st->tick_ud, seq);
		if (progress && (seq & 255) == 0 && cli_now() - last > 0.2) {
			last = cli_now();
			fprintf(stderr, "\r%s: %3.0f%% (%llu/%llu frames)", path,
				100.0 * (double)seq / (double)in->n_frames, (unsigned long long)seq,
				(unsigned long long)in->n_frames);
		}
		if (clean_out_error(co) < 0)
			break;
	}
	if (st)
		st->frames = seq;
	if (progress)
		fprintf(stderr, "\r%*s\r", 60, "");
	if (k < 0) {
		fprintf(stderr, PROG ": %s\n", err.msg);
		goto done;
	}
	int fr = dsp_engine_finish(e);
	if (fr < 0) {
		fprintf(stderr, PROG ": %s: fft settled tier: %s\n", path,
			fr == -ENOMEM ? "out of memory" : "a run's values overflow (not finite)");
		goto done;
	}
	if (clean_out_finish(co) < 0)
		goto done;
	if (clean_out_error(co) < 0 || (out && fflush(out) != 0)) {
		fprintf(stderr, PROG ": writing output: %s\n", strerror(errno ? errno : EIO));
		goto done;
	}
	if (st)
		st->gaps_filled = cs.filled; /* finish resolves the open gaps */
	if (o->summary)
		clean_out_summary(co, stderr);
	rc = 0;
done:
	cli_readahead_destroy(&ra); /* before the reader it reads */
	dsp_engine_destroy(&e);
	clean_out_destroy(&co);
	fmt_reader_destroy(&r);
	return rc;
}

/* -o DIR for --elan and several --csv inputs: made like mkdir -p. 0, or 1 with a message. */
static int make_out_dir(const char *dir)
{
	char bad[4096];
	int r = cli_mkdir_p(dir, bad, sizeof(bad));
	if (r < 0)
		fprintf(stderr, PROG ": -o %s: cannot create directory '%s': %s\n", dir, bad,
			strerror(-r));
	return r < 0;
}

/* The output stream's buffer: an NDJSON run writes ~15 kB per frame, which stdio's default
 * 4 KiB buffer turned into one write(2) per 4 KiB (system calls are costly, in VMs most). One
 * stream at a time uses it: stdout, or the one -o file being written. */
static char out_buf[1 << 20];

/* Write path via path.tmp.PID, renamed on success (a device or FIFO such as /dev/null: in
 * place). */
static FILE *open_tmp(const char *path, char *tmp, size_t len)
{
	FILE *f = fmt_outfile_open(path, tmp, len);
	if (!f)
		fprintf(stderr, PROG ": %s: %s\n", path, strerror(errno));
	else
		setvbuf(f, out_buf, _IOFBF, sizeof(out_buf));
	return f;
}

static int finish_tmp(FILE *f, const char *tmp, const char *path, int ok)
{
	int rc = fmt_outfile_close(f, tmp, path, ok);
	if (rc < 0 && ok)
		fprintf(stderr, PROG ": %s: %s\n", path, strerror(-rc));
	return ok && rc == 0 ? 0 : 1;
}

/* The corpus's one-file cleaner (clean_corpus.h): exactly the `mocap-clean INPUT -o OUTPUT`
 * branch of main, run in a child process per file. */
static int clean_file(void *ud, const char *input, const char *output, clean_file_stats *st)
{
	const opts *o = ud;
	opts one = *o;
	one.out = output;
	one.quiet = true;
	char name[128], tmp[4200];
	cli_stream_name(input, name, sizeof(name));
	FILE *f = open_tmp(output, tmp, sizeof(tmp));
	if (!f)
		return 1;
	int rc = clean_one(input, name, &one, o->cfg, f, st);
	return finish_tmp(f, tmp, output, rc == 0);
}

/* DIR_OR_FILE... -o OUTDIR [--jobs N] [--force] [--manifest FILE] [--shard K/N]. */
static int corpus_main(opts *o, int nin, char **in)
{
	if (!o->out)
		return usage_error("%s", "a corpus run (a directory, --jobs, --force, --manifest or --shard) needs -o OUTDIR");
	if (nin < 1 && !o->manifest)
		return usage_error("%s", "no input file, directory or --manifest");
	if (o->mode == CLEAN_ELAN || o->report || o->suggest || o->stream || o->config_out)
		return usage_error("%s", "a corpus run writes --ndjson, --csv or --to c3d|trc (no --elan, --report, --suggest-cutoffs, --stream)");
	if (o->speed && o->mode != CLEAN_C3D)
		return usage_error("%s", "--speed goes with --to c3d");
	static const char *const ext[] = { [CLEAN_NDJSON] = ".ndjson", [CLEAN_CSV] = ".csv",
					   [CLEAN_C3D] = ".c3d", [CLEAN_TRC] = ".trc" };
	proto_config cfg;
	proto_config_defaults(&cfg);
	char cerr[512] = "";
	if (o->config && proto_config_load_file(&cfg, o->config, cerr, sizeof(cerr)) < 0) {
		fprintf(stderr, PROG ": %s\n", cerr);
		proto_config_free(&cfg);
		return 1;
	}
	if (o->method >= 0)
		cfg.engine.method = (dsp_method)o->method;
	o->cfg = &cfg;
	clean_corpus_opts co = { .prog = PROG, .args = (const char *const *)in, .n_args = (size_t)nin,
				 .manifest = o->manifest, .outdir = o->out, .ext = ext[o->mode],
				 .config = o->config, .jobs = o->jobs ? o->jobs : clean_corpus_cpus(),
				 .shard_k = o->shard_k, .shard_n = o->shard_n, .force = o->force,
				 .quiet = o->quiet, .clean = clean_file, .clean_ud = o };
	int rc = clean_corpus_run(&co);
	proto_config_free(&cfg);
	return rc;
}

int main(int argc, char **argv)
{
	opts o = { .mode = CLEAN_NDJSON, .tier = DSP_TIER_SETTLED, .format = FMT_AUTO,
		   .method = -1 };
	enum { O_CONFIG = 256, O_NDJSON, O_CSV, O_TIER, O_STREAM, O_FORMAT, O_RATE, O_SPECTRUM,
	       O_SUMMARY, O_ELAN, O_EAF, O_ELANRAW, O_REPORT, O_METHOD, O_TO, O_SPEED, O_UNITS,
	       O_DEJITTER, O_SUGGEST, O_CONFIG_OUT, O_JOBS, O_FORCE, O_MANIFEST, O_SHARD, O_MERGE };
	static const struct option lo[] = {
		{ "config", required_argument, 0, O_CONFIG },
		{ "ndjson", no_argument, 0, O_NDJSON },
		{ "csv", no_argument, 0, O_CSV },
		{ "elan", no_argument, 0, O_ELAN },
		{ "eaf", no_argument, 0, O_EAF },
		{ "elan-raw", no_argument, 0, O_ELANRAW },
		{ "report", required_argument, 0, O_REPORT },
		{ "tier", required_argument, 0, O_TIER },
		{ "method", required_argument, 0, O_METHOD },
		{ "to", required_argument, 0, O_TO },
		{ "speed", no_argument, 0, O_SPEED },
		{ "units", required_argument, 0, O_UNITS },
		{ "dejitter", no_argument, 0, O_DEJITTER },
		{ "output", required_argument, 0, 'o' },
		{ "stream", required_argument, 0, O_STREAM },
		{ "format", required_argument, 0, O_FORMAT },
		{ "rate", required_argument, 0, O_RATE },
		{ "spectrum", required_argument, 0, O_SPECTRUM },
		{ "summary", no_argument, 0, O_SUMMARY },
		{ "suggest-cutoffs", no_argument, 0, O_SUGGEST },
		{ "config-out", required_argument, 0, O_CONFIG_OUT },
		{ "jobs", required_argument, 0, O_JOBS },
		{ "force", no_argument, 0, O_FORCE },
		{ "manifest", required_argument, 0, O_MANIFEST },
		{ "shard", required_argument, 0, O_SHARD },
		{ "merge-summaries", no_argument, 0, O_MERGE },
		{ "quiet", no_argument, 0, 'q' },
		{ "help", no_argument, 0, 'h' },
		{ "version", no_argument, 0, 'V' },
		{ 0, 0, 0, 0 },
	};
	static const char *spec[64];
	o.spectrum = spec;
	int c, modes = 0;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":o:qhV", lo, NULL)) != -1) {
		switch (c) {
		case O_CONFIG: o.config = optarg; break;
		case O_NDJSON: o.mode = CLEAN_NDJSON; modes++; break;
		case O_CSV: o.mode = CLEAN_CSV; modes++; break;
		case O_ELAN: o.mode = CLEAN_ELAN; modes++; break;
		case O_EAF: o.eaf = true; break;
		case O_ELANRAW: o.elan_raw = true; break;
		case O_REPORT: o.report = optarg; break;
		case O_TO:
			if (strcmp(optarg, "c3d") == 0)
				o.mode = CLEAN_C3D;
			else if (strcmp(optarg, "trc") == 0)
				o.mode = CLEAN_TRC;
			else if (strcmp(optarg, "csv") == 0)
				o.mode = CLEAN_CSV;
			else
				return usage_error("--to: expected c3d, trc or csv, got '%s'", optarg);
			modes++;
			break;
		case O_SPEED: o.speed = true; break;
		case O_DEJITTER: o.dejitter = true; break;
		case O_UNITS:
			if (!(fmt_units_mm(optarg) > 0))
				return usage_error("--units: expected mm, cm, m or in, got '%s'", optarg);
			o.units = optarg;
			break;
		case O_TIER:
			if (strcmp(optarg, "live") == 0)
				o.tier = DSP_TIER_LIVE;
			else if (strcmp(optarg, "settled") == 0)
				o.tier = DSP_TIER_SETTLED;
			else
				return usage_error("--tier: expected live or settled, got '%s'", optarg);
			break;
		case O_METHOD:
			if (strcmp(optarg, "iir") == 0)
				o.method = DSP_METHOD_IIR;
			else if (strcmp(optarg, "fft") == 0)
				o.method = DSP_METHOD_FFT;
			else
				return usage_error("--method: expected iir or fft, got '%s'", optarg);
			break;
		case 'o': o.out = optarg; break;
		case O_STREAM:
			if (!cli_stream_name_ok(optarg))
				return usage_error("--stream: '%s' is not a name of letters, digits, '_' or '-'", optarg);
			o.stream = optarg;
			break;
		case O_FORMAT: {
			int f = fmt_format_parse(optarg);
			if (f < 0)
				return usage_error("--format: unknown format '%s' (csv, htr, gtr, bvh, trc, c3d, xdf)", optarg);
			o.format = (fmt_format)f;
			break;
		}
		case O_RATE: {
			char *end;
			errno = 0;
			o.rate = strtod(optarg, &end);
			if (errno || *end || !(o.rate > 0) || !isfinite(o.rate))
				return usage_error("--rate: expected a number > 0, got '%s'", optarg);
			break;
		}
		case O_SPECTRUM:
			if (o.n_spectrum == sizeof(spec) / sizeof(spec[0]))
				return usage_error("--spectrum: at most %zu markers (use 'all')",
						   sizeof(spec) / sizeof(spec[0]));
			spec[o.n_spectrum++] = optarg;
			break;
		case O_SUMMARY: o.summary = true; break;
		case O_SUGGEST: o.suggest = true; break;
		case O_CONFIG_OUT: o.config_out = optarg; break;
		case O_JOBS: {
			char *end;
			errno = 0;
			long j = strtol(optarg, &end, 10);
			if (errno || *end || end == optarg || j < 1 || j > 1024)
				return usage_error("--jobs: expected a number of 1..1024, got '%s'", optarg);
			o.jobs = (int)j;
			break;
		}
		case O_FORCE: o.force = true; break;
		case O_MANIFEST: o.manifest = optarg; break;
		case O_SHARD: {
			int k, n, used = 0;
			if (sscanf(optarg, "%d/%d%n", &k, &n, &used) != 2 || optarg[used] || n < 1 ||
			    n > 100000 || k < 0 || k >= n || !isdigit((unsigned char)optarg[0]))
				return usage_error("--shard: expected K/N with 0 <= K < N <= 100000, got '%s'", optarg);
			o.shard_k = k;
			o.shard_n = n;
			break;
		}
		case O_MERGE: o.merge = true; break;
		case 'q': o.quiet = true; break;
		case 'h': usage(stdout); return 0;
		case 'V': printf(PROG " " MOCAPD_VERSION "\n"); return 0;
		case ':': return usage_error("option '%s' needs a value", argv[optind - 1]);
		default: return usage_error("unknown option '%s'", argv[optind - 1]);
		}
	}
	if (o.merge) {
		if (modes || o.jobs || o.force || o.manifest || o.shard_n || o.report || o.suggest)
			return usage_error("%s", "--merge-summaries takes OUTDIR_OR_CSV... and -o OUT.csv only");
		if (argc - optind < 1)
			return usage_error("%s", "--merge-summaries: no directory or summary file");
		return clean_summary_merge_main((const char *const *)argv + optind,
						(size_t)(argc - optind), o.out, PROG);
	}
	int corpus = o.jobs || o.force || o.manifest || o.shard_n;
	for (int i = optind; !corpus && i < argc; i++) {
		struct stat sb;
		corpus = stat(argv[i], &sb) == 0 && S_ISDIR(sb.st_mode);
	}
	if (corpus) {
		if (modes > 1)
			return usage_error("%s", "choose one of --ndjson, --csv and --to");
		return corpus_main(&o, argc - optind, argv + optind);
	}
	if (!modes && o.out) {
		/* -o OUT.c3d / OUT.trc: the marker file format from the extension */
		const char *dot = strrchr(o.out, '.');
		if (dot && strcasecmp(dot, ".c3d") == 0)
			o.mode = CLEAN_C3D;
		else if (dot && strcasecmp(dot, ".trc") == 0)
			o.mode = CLEAN_TRC;
	}
	if (modes > 1)
		return usage_error("%s", "choose one of --ndjson, --csv, --elan and --to");
	if (o.speed && o.mode == CLEAN_TRC)
		return usage_error("%s", "--speed: TRC has no room for speed; use C3D, --csv or --elan");
	if (o.speed && o.mode != CLEAN_C3D)
		return usage_error("%s", "--speed goes with C3D output (--csv and --elan always have speed)");
	if ((o.mode == CLEAN_C3D || o.mode == CLEAN_TRC) && argc - optind != 1)
		return usage_error("%s", "C3D and TRC output take one input file");
	if (o.mode == CLEAN_C3D && !o.out)
		return usage_error("%s", "C3D output needs -o OUT.c3d");
	if ((o.eaf || o.elan_raw) && o.mode != CLEAN_ELAN)
		return usage_error("%s", "--eaf and --elan-raw go with --elan");
	int nin = argc - optind;
	if (nin < 1)
		return usage_error("%s", "no input file");
	if (o.stream && nin > 1)
		return usage_error("%s", "--stream takes one input file only");
	if (o.config_out && !o.suggest)
		return usage_error("%s", "--config-out goes with --suggest-cutoffs");
	if (o.suggest && (o.report || o.mode != CLEAN_NDJSON || o.summary || o.n_spectrum ||
			  o.out || o.eaf || o.elan_raw))
		return usage_error("%s", "--suggest-cutoffs takes FILE..., --config, --config-out, --ndjson, --stream, --format and --rate only");
	if (o.report && (nin != 1 || modes || o.out))
		return usage_error("%s", "--report takes one input file, without --ndjson/--csv/--elan/-o");
	int multi_dir = nin > 1 && o.mode == CLEAN_CSV;
	if (multi_dir && !o.out)
		return usage_error("%s", "several inputs with --csv need -o DIRECTORY");
	if (o.mode == CLEAN_ELAN && !o.out)
		return usage_error("%s", "--elan needs -o DIRECTORY");

	proto_config cfg;
	proto_config_defaults(&cfg);
	char cerr[512] = "";
	if (o.config && proto_config_load_file(&cfg, o.config, cerr, sizeof(cerr)) < 0) {
		fprintf(stderr, PROG ": %s\n", cerr);
		proto_config_free(&cfg);
		return 1;
	}
	if (o.method >= 0)
		cfg.engine.method = (dsp_method)o.method;
	if (o.report) {
		char sname[128], rerr[600] = "";
		cli_stream_name(argv[optind], sname, sizeof(sname));
		clean_report_opts ro = { .input = argv[optind], .stream = o.stream ? o.stream : sname,
					 .format = o.format, .rate = o.rate, .units = o.units,
					 .dejitter = o.dejitter };
		int rr = clean_report_write(o.report, &ro, &cfg, rerr, sizeof(rerr));
		if (rr < 0)
			fprintf(stderr, PROG ": %s\n", rerr);
		proto_config_free(&cfg);
		return rr < 0 ? 1 : 0;
	}
	/* Stream names: unique per input. */
	char (*names)[128] = calloc((size_t)nin, sizeof(*names));
	if (!names)
		return 1;
	for (int i = 0; i < nin; i++) {
		if (o.stream)
			snprintf(names[i], sizeof(names[i]), "%s", o.stream);
		else
			cli_stream_name(argv[optind + i], names[i], sizeof(names[i]));
		for (int k = 0, dup = 1; k < i; k++)
			if (strcmp(names[k], names[i]) == 0) {
				size_t l = strlen(names[i]);
				snprintf(names[i] + (l > 100 ? 100 : l), 28, "_%d", ++dup);
				k = -1;
			}
	}
	int rc = 0;
	if (!o.suggest && (o.mode == CLEAN_ELAN || multi_dir))
		rc = make_out_dir(o.out);
	if (rc) {
		/* the message is out */
	} else if (o.suggest) {
		const char **sn = calloc((size_t)nin, sizeof(*sn));
		if (!sn) {
			rc = 1;
		} else {
			for (int i = 0; i < nin; i++)
				sn[i] = names[i];
			clean_suggest_opts so = { .format = o.format, .rate = o.rate, .json = modes > 0,
						  .config_out = o.config_out, .prog = PROG };
			rc = clean_suggest_main(argv + optind, nin, sn, &so, &cfg, stdout);
			free(sn);
		}
	} else if (o.mode == CLEAN_ELAN) {
		for (int i = 0; i < nin && rc == 0; i++)
			rc = clean_one(argv[optind + i], names[i], &o, &cfg, NULL, NULL);
	} else if (!o.out) {
		if (!isatty(1))
			setvbuf(stdout, out_buf, _IOFBF, sizeof(out_buf));
		for (int i = 0; i < nin && rc == 0; i++)
			rc = validate(argv[optind + i], &o);
		for (int i = 0; i < nin && rc == 0; i++)
			rc = clean_one(argv[optind + i], names[i], &o, &cfg, stdout, NULL);
	} else if (multi_dir) {
		for (int i = 0; i < nin && rc == 0; i++) {
			char path[4096], tmp[4200];
			snprintf(path, sizeof(path), "%s/%s.csv", o.out, names[i]);
			FILE *f = open_tmp(path, tmp, sizeof(tmp));
			if (!f) {
				rc = 1;
				break;
			}
			rc = clean_one(argv[optind + i], names[i], &o, &cfg, f, NULL);
			rc = finish_tmp(f, tmp, path, rc == 0);
		}
	} else {
		char tmp[4200];
		FILE *f = open_tmp(o.out, tmp, sizeof(tmp));
		if (!f) {
			rc = 1;
		} else {
			for (int i = 0; i < nin && rc == 0; i++)
				rc = clean_one(argv[optind + i], names[i], &o, &cfg, f, NULL);
			rc = finish_tmp(f, tmp, o.out, rc == 0);
		}
	}
	free(names);
	proto_config_free(&cfg);
	return rc;
}
