/* daemon/ingest.h — decode and validate one ingest message (DESIGN.md §4):
 *   {"type":"stream","v":1,"stream":"s1","rate":120,"units":"mm","markers":[...],"classes":{...}}
 *   {"type":"frame","v":1,"stream":"s1","seq":0,"t":0.0,"pos":[[x,y,z],null,...]}
 *   {"type":"end","v":1,"stream":"s1"}
 * Everything a peer sends is checked here against the limits; a rejection comes back as a reason
 * that names the field at fault ("pos[3][1]: not a number"). Positions are scaled to mm.
 */
#ifndef MOCAP_DAEMON_INGEST_H
#define MOCAP_DAEMON_INGEST_H

#include <stddef.h>
#include <stdint.h>

#define INGEST_STREAM_MAX 101   /* stream name bytes incl. NUL: [A-Za-z0-9_-]{1,100} */

typedef enum ingest_kind {
	INGEST_STREAM = 1,
	INGEST_FRAME,
	INGEST_END,
} ingest_kind;

typedef struct ingest_limits {
	size_t max_markers;
} ingest_limits;

typedef struct ingest_msg {
	ingest_kind kind;
	char stream[INGEST_STREAM_MAX];
	/* stream */
	double rate;
	double scale;           /* units -> mm */
	char units[8];
	size_t n_markers;
	char **markers;         /* owned: n_markers strings */
	char **classes;         /* owned: n_markers entries, NULL where not given */
	/* frame */
	uint64_t seq;
	double t;               /* NAN when absent */
	size_t n_pos;
	double *pos;            /* owned: 3*n_pos mm, NAN for null */
} ingest_msg;

/* Decode data[len]. On success fills *m (caller frees with ingest_msg_clear) and returns 0.
 * On rejection returns -EINVAL (or -ENOMEM), leaves *m cleared except m->stream when the
 * stream name could be read, and writes the reason into reason[rlen]. */
int ingest_decode(const char *data, size_t len, const ingest_limits *lim, ingest_msg *m,
		  char *reason, size_t rlen);

void ingest_msg_clear(ingest_msg *m);

/* 1 when s is a valid stream name. */
int ingest_stream_name_ok(const char *s);

#endif
