/* client/sub/sub_out.h — mocap-sub's output formats: NDJSON (exactly mocap-clean --ndjson's line
 * {"topic":"<topic>","msg":<message bytes verbatim>}), CSV (one row per frame message of one
 * tier, the columns of mocap-clean --csv), ELAN files (formats/elan.h: DIR/<stream>.csv and
 * <stream>_tsconf.xml, the columns of mocap-clean --elan; written live: crash-safe), and one
 * short line per message.
 * Writes to a FILE the caller owns (never closed here).
 */
#ifndef MOCAP_CLIENT_SUB_OUT_H
#define MOCAP_CLIENT_SUB_OUT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

typedef enum sub_mode { SUB_HUMAN = 0, SUB_NDJSON, SUB_CSV, SUB_ELAN } sub_mode;

typedef struct sub_out sub_out;

/* settled: the CSV tier (true = settled.<s>, false = frame.<s>). NULL when out of memory.
 * Caller owns the result (sub_out_destroy). */
sub_out *sub_out_create(FILE *f, sub_mode mode, bool settled);

/* Accepts NULL and *o == NULL; sets *o to NULL. ELAN files are written as messages come (valid
 * up to the last row at any time) and stay. */
void sub_out_destroy(sub_out **o);

/* SUB_ELAN only, before the first message: the directory (borrowed, must outlive o) and whether to
 * write <stream>.eaf too. The files are started by the first stream message seen. */
void sub_out_elan(sub_out *o, const char *dir, bool eaf);

/* Finish the output: ELAN's tsconf is rewritten a last time and the CSV closed (nothing to do for
 * the other modes, nor after a write error: see sub_out_errmsg). 0, or negative errno with a
 * one-line message in err. */
int sub_out_finish(sub_out *o, char *err, size_t errlen);

/* One received message: topic (tlen bytes) and its JSON body. wanted: the user's topics cover
 * it (otherwise it only feeds the bookkeeping: stream messages give the CSV columns and marker
 * names). Returns 1 when something was written, 0 when not, -EIO after a write error (sticky) or
 * -ENOMEM. A message that does not parse is skipped in CSV and human modes (NDJSON copies it). */
int sub_out_message(sub_out *o, const char *topic, size_t tlen, const char *msg, size_t len,
		    bool wanted);

/* Once no message is waiting: ELAN's tsconf is rewritten if a second has passed since the last
 * time and rows came (rows reach the CSV as they come; a second of the stream's rows also
 * rewrites it). 0 or negative errno (sticky, see sub_out_errmsg). */
int sub_out_flush(sub_out *o);

/* After an ELAN write error: "<file>: <reason>" (valid until destroy); NULL otherwise (for the
 * other modes the caller's FILE failed). */
const char *sub_out_errmsg(const sub_out *o);

/* Messages skipped because they did not parse or did not fit the CSV (counted for the report). */
unsigned long sub_out_skipped(const sub_out *o);

/* The errno of the first failed write to the FILE (EIO when unknown), 0 when none failed. */
int sub_out_errno(const sub_out *o);

#endif
