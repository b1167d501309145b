/* formats/htr_head.h — the one HTR/GTR grammar of formats/: the file's structure as written,
 * read by the position reader (htr.c) and the animation loader (anim_htr.c), which both sit above
 * this object and apply their own conversions (the reader: units to mm, angles to radians,
 * frame numbers and SF dropped; the loader: nothing, values as written).
 *
 * One pass over the file through a pread cursor reads [Header] (case-insensitive keys; counts,
 * rate, Euler order, units checked), [SegmentNames&Hierarchy] (GTR: absent or every parent
 * GLOBAL; [BasePosition] then names the segments, all roots), [BasePosition] (six numbers, an
 * optional BoneLength), and for each segment section its offset and row count; inside a section a
 * row is counted from its first byte alone (fmt_cursor_skip_rows); it stops at [EndOfFile] (junk
 * may follow) or EOF. '#' starts a comment anywhere, CRLF and a UTF-8 BOM are accepted. A data row
 * is "frame Tx Ty Tz Rx Ry Rz [SF]": the frame number and SF are free text to the grammar (rows
 * are indexed by position; some writers put 0 for SF), the six values numbers, at most 8 tokens.
 * Rows beyond NumFrames are counted, never parsed. Errors: one line "path:line: what".
 * Internal to formats/.
 */
#ifndef MOCAP_FORMATS_HTR_HEAD_H
#define MOCAP_FORMATS_HTR_HEAD_H

#include <stdint.h>
#include <sys/types.h>

#include "formats/reader.h"
#include "formats/textio.h"

/* Buffer of the indexing pass. */
#define HTR_INDEX_READ_AHEAD ((size_t)256 << 10)

typedef struct fmt_htr_hseg {
	int parent;             /* segment index, -1 = GLOBAL */
	char *name;             /* while reading; moved to names[] when the list is complete */
	char *parent_name;      /* while reading; freed after resolution */
	uint64_t hier_line;     /* line of its hierarchy row ([BasePosition] row in GTR) */
	int have_base;
	double base[6];         /* [BasePosition] Tx Ty Tz Rx Ry Rz as written */
	double bone_length;     /* its 7th value as written; 0 when absent, NaN when not a number */
	int have_section;
	uint64_t sec_line;      /* line of "[name]" */
	off_t sec_off;          /* offset of the line after "[name]" */
	uint64_t rows;          /* data rows in the section */
	uint64_t last_line;     /* last line of the section (for "too few rows" errors) */
} fmt_htr_hseg;

typedef struct fmt_htr_head {
	const char *path;       /* borrowed, for messages */
	size_t n;               /* segments, in the order listed */
	size_t cap;             /* allocated entries of seg */
	fmt_htr_hseg *seg;      /* owned */
	char **names;           /* owned n names once the list is complete (after a successful
				 * read); a caller may take them (set the entries NULL) */
	size_t *sorted;         /* owned: indices sorted by name, for lookup */
	size_t *order;          /* owned: parents before children */
	char euler[4];          /* EulerRotationOrder upper case ("ZYX" when absent) */
	int radians;            /* RotationUnits Radians (0: Degrees, also when absent) */
	char units[16];         /* CalibrationUnits as written (mm, cm or m), "" when absent */
	uint64_t n_frames;      /* NumFrames (>= 1) */
	long long n_segments;   /* NumSegments, -1 if absent */
	double rate;            /* DataFrameRate (> 0) */
	int gtr;                /* GTR: no hierarchy, every segment a root */
	int list_from_base;     /* GTR without [SegmentNames&Hierarchy]: [BasePosition] names */
	int keep_header;        /* set by the caller: keep the [Header] lines below */
	size_t n_header;
	char **header;          /* owned: [Header] lines (comments stripped, blank ones skipped) in
				 * file order, when keep_header; a caller may take them */
} fmt_htr_head;

/* Read the structure of the HTR file on fd (borrowed, read with pread) into h, which the caller
 * zeroes and may preset: path, gtr (opened as GTR), keep_header. Returns 0 or negative errno
 * with err filled; h is to be freed with fmt_htr_head_free in either case. */
int fmt_htr_head_read(fmt_htr_head *h, int fd, fmt_error *err);

/* Free what h owns (names and header lines still in it); h is left zeroed but for path. */
void fmt_htr_head_free(fmt_htr_head *h);

/* One data row l of segment seg (comment stripped, not blank; tokens cut in place), at line:
 * the six numbers into v, and the frame-number and SF tokens into *frame / *sf (either pointer
 * may be NULL; *sf = NULL when the row has 7 tokens). A line that starts a section (or l NULL:
 * the section ended) is "[seg]: frame <frame + 1> missing". Returns 0 or -EINVAL with err
 * filled. */
int fmt_htr_head_row(const char *path, const char *seg, char *l, uint64_t line, uint64_t frame,
		     double v[6], char **frame_tok, char **sf, fmt_error *err);

#endif
