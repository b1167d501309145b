/* client/convert/convert.c — mocap-convert: any supported motion-capture file to marker CSV, or a
 * summary of it (--info: format, rate, frames, markers, units, gaps per marker). Streams frame
 * by frame through fmt_reader, so memory does not grow with the recording's length.
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "client/common/cli.h"
#include "client/common/cli_readahead.h"
#include "config.h"
#include "formats/csv_write.h"
#include "formats/reader.h"
#include "formats/xdf.h"
#include "proto/jsonw.h"
#include "proto/msg.h"

static const char USAGE[] =
	"usage: mocap-convert FILE -o OUT.csv|OUT.ndjson [--format F] [--rate HZ] [--units U]\n"
	"                     [--stream NAME] [--dejitter]\n"
	"       mocap-convert FILE --info [--format F] [--rate HZ] [--units U] [--stream NAME]\n"
	"\n"
	"Convert a motion-capture recording (HTR/GTR, BVH, TRC, C3D, XDF or marker CSV) to marker\n"
	"CSV (time,<m>_x,<m>_y,<m>_z,... in millimetres, 17 significant digits, empty = missing),\n"
	"or to the ingest messages mocap-feed would send (-o OUT.ndjson: stream, frames, end).\n"
	"\n"
	"  -o, --output FILE   write the CSV to FILE ('-' = standard output); a name ending in\n"
	"                      .ndjson gets mocapd's ingest messages, one per line\n"
	"  -f, --format F      input format: auto (default), csv, htr, gtr, bvh, trc, c3d, xdf\n"
	"  -u, --units U       unit of a file that declares none (BVH, CSV, XDF without <unit>):\n"
	"                      mm (default), cm, m or in\n"
	"  -s, --stream NAME   XDF: the LSL stream to read (default: the only MoCap stream); with\n"
	"                      .ndjson output also the ingest stream name (default: file name)\n"
	"  --dejitter          XDF: fit regular streams' time stamps to a line (pyxdf's dejitter)\n"
	"  -r, --rate HZ       override the file's frame rate (times become index / HZ\n"
	"                      for formats without a time column)\n"
	"  -i, --info          print format, rate, frames, markers, units and gaps per marker;\n"
	"                      for XDF first every stream: type, channels, rate, samples\n"
	"  -h, --help          this help\n"
	"  -V, --version       print the version\n"
	"\n"
	"Exit status: 0 ok, 1 runtime error, 2 usage error.\n";

__attribute__((format(printf, 1, 2)))
static int usage_error(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	fputs("mocap-convert: ", stderr);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fputs(" (try --help)\n", stderr);
	return 2;
}

/* Per-marker gap bookkeeping for --info. */
typedef struct gap_count {
	unsigned long long gaps;     /* runs of consecutive missing frames */
	unsigned long long missing;  /* missing frames */
	unsigned long long longest;  /* longest run */
	unsigned long long run;      /* current run */
} gap_count;

static int do_info(fmt_reader *r, const char *path)
{
	const fmt_info *in = fmt_reader_info(r);
	size_t n = in->n_markers;
	double *pos = malloc((3 * n + 1) * sizeof(*pos));
	gap_count *g = calloc(n + 1, sizeof(*g));
	if (!pos || !g) {
		fprintf(stderr, "mocap-convert: %s: out of memory\n", path);
		free(pos);
		free(g);
		return 1;
	}
	fmt_error err;
	unsigned long long frames = 0;
	double t = 0, t0 = 0;
	int rc;
	char uw[300] = "";
	while ((rc = fmt_reader_next(r, pos, &t, &err)) == 1) {
		if (frames == 0) {
			t0 = t;
			fmt_units_check(in, pos, uw, sizeof(uw));
		}
		frames++;
		for (size_t m = 0; m < n; m++) {
			int miss = isnan(pos[3 * m]) || isnan(pos[3 * m + 1]) || isnan(pos[3 * m + 2]);
			if (miss) {
				if (g[m].run++ == 0)
					g[m].gaps++;
				g[m].missing++;
				if (g[m].run > g[m].longest)
					g[m].longest = g[m].run;
			} else {
				g[m].run = 0;
			}
		}
	}
	if (rc < 0) {
		fprintf(stderr, "mocap-convert: %s\n", err.msg);
		free(pos);
		free(g);
		return 1;
	}
	printf("file:     %s\n", path);
	printf("format:   %s\n", fmt_format_name(in->format));
	printf("rate:     %.17g Hz\n", in->rate);
	printf("frames:   %llu", frames);
	if (in->n_frames && in->n_frames != frames)
		printf(" (header announces %llu)", (unsigned long long)in->n_frames);
	printf("\n");
	printf("duration: %.6f s (t %.6f .. %.6f)\n", frames ? t - t0 : 0.0, t0, t);
	printf("markers:  %zu\n", n);
	if (in->units_assumed)
		printf("units:    not declared, assumed %s (written as mm)\n", in->units);
	else
		printf("units:    %s (written as mm)\n", in->units);
	if (uw[0])
		printf("warning:  %s\n", uw);
	printf("%-32s %8s %10s %10s%s\n", "marker", "gaps", "missing", "longest",
	       in->parents ? "  parent" : "");
	for (size_t m = 0; m < n; m++) {
		printf("%-32s %8llu %10llu %10llu", in->names[m], g[m].gaps, g[m].missing,
		       g[m].longest);
		if (in->parents)
			printf("  %s", in->parents[m] < 0 ? "-" : in->names[in->parents[m]]);
		printf("\n");
	}
	free(pos);
	free(g);
	return ferror(stdout) ? 1 : 0;
}

static int do_convert(fmt_reader *r, const char *path, const char *out)
{
	const fmt_info *in = fmt_reader_info(r);
	FILE *f = strcmp(out, "-") == 0 ? stdout : fopen(out, "wb");
	if (!f) {
		fprintf(stderr, "mocap-convert: %s: %s\n", out, strerror(errno));
		return 1;
	}
	/* 1 MiB of output per write(2), not stdio's 4 KiB (a CSV row of 58 markers is ~3 kB) */
	static char obuf[1 << 20];
	if (f != stdout || !isatty(1))
		setvbuf(f, obuf, _IOFBF, sizeof(obuf));
	int status = 1;
	cli_readahead *ra = NULL; /* frames read on a second thread while this one writes */
	int ro = cli_readahead_create(&ra, r, 1);
	fmt_csv_writer *w = fmt_csv_writer_create(f, in->names, in->n_markers);
	if (!w || ro < 0) {
		fprintf(stderr, "mocap-convert: %s: %s\n", out,
			ro < 0 ? "out of memory" :
			errno == EINVAL ? "a marker name cannot be written to CSV (',' '\"' or newline)" :
			strerror(errno));
		goto out;
	}
	fmt_error err;
	double t;
	int rc;
	const double *pos;
	while ((rc = cli_readahead_next(ra, &pos, &t, &err)) == 1) {
		if ((rc = fmt_csv_writer_write(w, t, pos)) < 0) {
			fprintf(stderr, "mocap-convert: %s: %s\n", out, strerror(-rc));
			goto out;
		}
	}
	if (rc < 0) {
		fprintf(stderr, "mocap-convert: %s\n", err.msg);
		goto out;
	}
	if (fmt_csv_writer_flush(w) < 0) {
		fprintf(stderr, "mocap-convert: %s: write error\n", out);
		goto out;
	}
	status = 0;
out:
	cli_readahead_destroy(&ra);
	fmt_csv_writer_destroy(&w);
	if (f != stdout && fclose(f) != 0 && status == 0) {
		fprintf(stderr, "mocap-convert: %s: %s\n", out, strerror(errno));
		status = 1;
	}
	(void)path;
	return status;
}

/* -o OUT.ndjson: exactly what mocap-feed --dry-run --fast prints (proto/PROTOCOL.md). */
static int do_ndjson(fmt_reader *r, const char *out, const char *stream)
{
	const fmt_info *in = fmt_reader_info(r);
	FILE *f = strcmp(out, "-") == 0 ? stdout : fopen(out, "wb");
	if (!f) {
		fprintf(stderr, "mocap-convert: %s: %s\n", out, strerror(errno));
		return 1;
	}
	size_t nm = in->n_markers;
	proto_jsonw *w = proto_jsonw_create(64 + nm * 80);
	double *pos = malloc((nm ? nm : 1) * 3 * sizeof(double));
	int status = 1, rc;
	if (!w || !pos) {
		fprintf(stderr, "mocap-convert: out of memory\n");
		goto out;
	}
	proto_msg_ingest_stream(w, stream, in->rate, "mm", nm, in->names, NULL, in->parents);
	fwrite(w->data, 1, w->len, f);
	fputc('\n', f);
	fmt_error err;
	double t;
	uint64_t seq = 0;
	while ((rc = fmt_reader_next(r, pos, &t, &err)) == 1) {
		proto_jsonw_reset(w);
		proto_msg_ingest_frame(w, stream, seq++, t, nm, pos);
		fwrite(w->data, 1, w->len, f);
		fputc('\n', f);
	}
	if (rc < 0) {
		fprintf(stderr, "mocap-convert: %s\n", err.msg);
		goto out;
	}
	proto_jsonw_reset(w);
	proto_msg_ingest_end(w, stream);
	fwrite(w->data, 1, w->len, f);
	fputc('\n', f);
	if (proto_jsonw_error(w) || ferror(f)) {
		fprintf(stderr, "mocap-convert: %s: write error\n", out);
		goto out;
	}
	status = 0;
out:
	proto_jsonw_destroy(&w);
	free(pos);
	if (f != stdout && fclose(f) != 0 && status == 0) {
		fprintf(stderr, "mocap-convert: %s: %s\n", out, strerror(errno));
		status = 1;
	}
	return status;
}

/* --info of an XDF file: every stream of it. Returns 0, or 1 when the file does not load. */
static int xdf_streams(const char *path, const fmt_options *opt)
{
	fmt_error err = { "" };
	fmt_xdf_opts xo = { .dejitter = opt->dejitter };
	fmt_xdf *x = fmt_xdf_load(path, &xo, &err);
	if (!x) {
		fprintf(stderr, "mocap-convert: %s\n", err.msg);
		return 1;
	}
	printf("file:     %s\n", path);
	printf("format:   xdf %s, %zu streams, %zu chunks, %zu boundaries\n", x->version,
	       x->n_streams, x->n_chunks, x->n_boundaries);
	printf("%-10s %-32s %-14s %-8s %8s %10s %10s %8s %s\n", "stream", "name", "type", "format",
	       "channels", "rate Hz", "samples", "offsets", "mocap");
	for (size_t i = 0; i < x->n_streams; i++) {
		const fmt_xdf_stream *s = &x->streams[i];
		printf("%-10u %-32s %-14s %-8s %8zu %10.6g %10llu %8zu %s\n", s->id, s->name, s->type,
		       fmt_xdf_format_name(s->format), s->n_channels, s->srate,
		       (unsigned long long)s->n_samples, s->n_offsets,
		       fmt_xdf_is_mocap(x, s) ? "yes" : "no");
	}
	fmt_xdf_destroy(&x);
	return 0;
}

static int is_xdf(const char *path, fmt_format fmt)
{
	if (fmt == FMT_XDF)
		return 1;
	if (fmt != FMT_AUTO)
		return 0;
	FILE *f = fopen(path, "rb");
	char m[4] = { 0 };
	int yes = f && fread(m, 1, 4, f) == 4 && memcmp(m, "XDF:", 4) == 0;
	if (f)
		fclose(f);
	return yes;
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "output", required_argument, NULL, 'o' },
		{ "format", required_argument, NULL, 'f' },
		{ "rate", required_argument, NULL, 'r' },
		{ "info", no_argument, NULL, 'i' },
		{ "units", required_argument, NULL, 'u' },
		{ "stream", required_argument, NULL, 's' },
		{ "dejitter", no_argument, NULL, 'D' },
		{ "help", no_argument, NULL, 'h' },
		{ "version", no_argument, NULL, 'V' },
		{ NULL, 0, NULL, 0 },
	};
	const char *out = NULL;
	fmt_format fmt = FMT_AUTO;
	fmt_options opt = { 0 };
	int info = 0, c;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":o:f:r:u:s:ihV", longopts, NULL)) != -1) {
		switch (c) {
		case 'u':
			if (!(fmt_units_mm(optarg) > 0))
				return usage_error("--units '%s': expected mm, cm, m or in", optarg);
			opt.units = optarg;
			break;
		case 's':
			opt.stream = optarg;
			break;
		case 'D':
			opt.dejitter = 1;
			break;
		case 'o':
			out = optarg;
			break;
		case 'f': {
			int f = fmt_format_parse(optarg);
			if (f < 0)
				return usage_error("--format '%s': expected auto, csv, htr, gtr, bvh, trc, c3d or xdf",
						   optarg);
			fmt = (fmt_format)f;
			break;
		}
		case 'r': {
			char *end;
			errno = 0;
			opt.rate = strtod(optarg, &end);
			if (end == optarg || *end || errno || !(opt.rate > 0) || !isfinite(opt.rate))
				return usage_error("--rate '%s': expected a positive number of Hz",
						   optarg);
			break;
		}
		case 'i':
			info = 1;
			break;
		case 'h':
			fputs(USAGE, stdout);
			return 0;
		case 'V':
			printf("mocap-convert %s\n", MOCAPD_VERSION);
			return 0;
		case ':':
			return usage_error("option '%s' needs a value", argv[optind - 1]);
		default:
			return usage_error("unknown option '%s'", argv[optind - 1]);
		}
	}
	if (optind != argc - 1)
		return usage_error("%s", optind >= argc ? "no input FILE" : "more than one input FILE");
	if (!info && !out)
		return usage_error("%s", "no output: give -o OUT.csv (or --info)");
	const char *path = argv[optind];
	fmt_error err;
	int xdf = info && is_xdf(path, fmt);
	if (xdf) {
		if (xdf_streams(path, &opt) != 0)
			return 1;
		fflush(stdout);
	}
	fmt_reader *r = fmt_reader_open(path, fmt, &opt, &err);
	if (!r) {
		if (xdf) {
			/* the stream list is the answer when no MoCap stream can be read */
			printf("markers:  none (%s)\n", err.msg);
			return 0;
		}
		fprintf(stderr, "mocap-convert: %s\n", err.msg);
		return 1;
	}
	if (xdf)
		printf("\n");
	const char *dot = out ? strrchr(out, '.') : NULL;
	int ndjson = dot && strcmp(dot, ".ndjson") == 0;
	char sname[CLI_STREAM_NAME_MAX];
	if (ndjson) {
		if (opt.stream && cli_stream_name_ok(opt.stream))
			snprintf(sname, sizeof(sname), "%s", opt.stream);
		else
			cli_stream_name(path, sname, sizeof(sname));
	}
	int status = info ? do_info(r, path) : ndjson ? do_ndjson(r, out, sname) :
						  do_convert(r, path, out);
	fmt_reader_destroy(&r);
	return status;
}
