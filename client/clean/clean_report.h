/* client/clean/clean_report.h — mocap-clean --report: one self-contained HTML file with the dashboard's
 * panels for a whole recording (data embedded as base64 Float32/Float64/byte arrays, the page's
 * CSS and scripts inlined from the dashboard's web root), which opens from disk without a server.
 */
#ifndef MOCAP_CLIENT_CLEAN_REPORT_H
#define MOCAP_CLIENT_CLEAN_REPORT_H

#include "formats/reader.h"
#include "proto/config.h"

typedef struct clean_report_opts {
	const char *input;       /* recording to read */
	const char *stream;      /* stream name shown in the page */
	fmt_format format;       /* FMT_AUTO to detect */
	double rate;             /* > 0 overrides the file's rate */
	const char *web_root;    /* directory with plot.js, dash.js, style.css; NULL = default */
	const char *units;       /* unit of a file that declares none (NULL = mm) */
	int dejitter;            /* XDF: dejitter time stamps */
} clean_report_opts;

/* The dashboard's directory: $MOCAP_WEB_ROOT, else the installed datadir/mocapd/web, else the
 * source tree's client/web (when run from the build dir). Borrowed static string. */
const char *clean_report_web_root(void);

/* Run the engine over o->input (every marker's spectrum on) and write the report to out_path
 * (through out_path.tmp.PID, renamed at the end: an error leaves no partial file). cfg: engine
 * settings (borrowed). Returns 0, or -errno with a one-line reason naming the file in err. */
int clean_report_write(const char *out_path, const clean_report_opts *o, const proto_config *cfg,
		       char *err, size_t errlen);

#endif
