/* formats/anim.c — the in-memory skeleton animation (formats/anim.h), its file level: format
 * detection, load and the atomic save (PATH.tmp.PID, renamed on success). Calls down into the
 * BVH and HTR parsers and writers (anim_bvh.c, anim_htr.c), which call down into the joint
 * table and number output of anim_data.c; nothing there calls back up.
 */
#include "formats/anim_priv.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "formats/reader_priv.h"
#include "formats/textio.h"
#include "formats/outfile.h"

static fmt_format sniff(const char *path)
{
	FILE *f = fopen(path, "r");
	if (!f)
		return FMT_AUTO;
	char line[256];
	fmt_format r = FMT_AUTO;
	for (int first = 1; r == FMT_AUTO && fgets(line, sizeof line, f); first = 0) {
		char *s = line;
		if (first && (unsigned char)s[0] == 0xef && (unsigned char)s[1] == 0xbb &&
		    (unsigned char)s[2] == 0xbf)
			s += 3; /* a UTF-8 BOM, as the position reader */
		while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n')
			s++;
		if (!*s || *s == '#')
			continue;
		if (strncasecmp(s, "HIERARCHY", 9) == 0)
			r = FMT_BVH;
		else if (*s == '[') /* as the position reader: HTR or GTR, [Header] or not */
			r = FMT_HTR;
		else
			break;
	}
	fclose(f);
	if (r == FMT_AUTO) {
		const char *dot = strrchr(path, '.');
		if (dot && strcasecmp(dot, ".bvh") == 0)
			r = FMT_BVH;
		else if (dot && strcasecmp(dot, ".htr") == 0)
			r = FMT_HTR;
		else if (dot && strcasecmp(dot, ".gtr") == 0)
			r = FMT_GTR;
	}
	return r;
}

fmt_anim *fmt_anim_load(const char *path, fmt_format fmt, fmt_error *err)
{
	FILE *probe = fopen(path, "r");
	if (!probe) {
		fmt_err_set(err, "%s: %s", path, strerror(errno));
		return NULL;
	}
	fclose(probe);
	if (fmt == FMT_AUTO)
		fmt = sniff(path);
	int gtr = fmt == FMT_GTR; /* HTR without hierarchy: the same loader and writer */
	if (gtr)
		fmt = FMT_HTR;
	if (fmt != FMT_BVH && fmt != FMT_HTR) {
		fmt_err_set(err, "%s: not a BVH, HTR or GTR file (rotation data is needed)", path);
		return NULL;
	}
	fmt_anim *a = calloc(1, sizeof *a);
	if (!a) {
		fmt_err_set(err, "%s: out of memory", path);
		return NULL;
	}
	a->format = fmt;
	a->deg_per_unit = 1.0;
	int rc = fmt == FMT_BVH ? fmt_anim_bvh_load(a, path, err) : fmt_anim_htr_load(a, path, gtr, err);
	if (rc < 0) {
		fmt_anim_destroy(&a);
		return NULL;
	}
	for (size_t j = 0; j < a->n_joints; j++) {
		fmt_anim_joint *jt = &a->joints[j];
		for (int c = 0; c < jt->nch; c++)
			if (jt->ch[c] >= FMT_CH_XROT && jt->ch[c] <= FMT_CH_ZROT)
				jt->rot[jt->ch[c] - FMT_CH_XROT] = (int)(jt->ch0 + (size_t)c);
	}
	return a;
}

int fmt_anim_save(const fmt_anim *a, const char *path, fmt_error *err)
{
	char tmp[4200];
	FILE *f = fmt_outfile_open(path, tmp, sizeof tmp); /* devices / FIFOs in place */
	if (!f) {
		int e = errno;
		fmt_err_set(err, "%s: %s", path, strerror(e));
		return -e;
	}
	int rc = a->format == FMT_BVH ? fmt_anim_bvh_save(a, f) : fmt_anim_htr_save(a, f);
	int cr = fmt_outfile_close(f, tmp, path, rc == 0);
	if (rc == 0)
		rc = cr;
	if (rc < 0)
		fmt_err_set(err, "%s: %s", path, strerror(-rc));
	return rc;
}
