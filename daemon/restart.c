/* daemon/restart.c — see restart.h. */
#include "daemon/restart.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon/log.h"

int64_t daemon_restart_resume_after(const json_t *msg)
{
	json_t *v = json_object_get(msg, "resume_after");
	if (!json_is_integer(v) || json_integer_value(v) < 0)
		return -1;
	return (int64_t)json_integer_value(v);
}

bool daemon_restart_still_open(server *sv, const char *name, const proto_stream_desc *d)
{
	dstream *s = server_find(sv, name);
	if (!s || s->n_markers != d->n_markers)
		return false;
	for (size_t i = 0; i < d->n_markers; i++)
		if (strcmp(s->markers[i], d->markers[i]) != 0)
			return false;
	return true;
}

void daemon_restart_opened(server *sv, const char *name, uint64_t after)
{
	dstream *s = server_find(sv, name);
	if (!s)
		return; /* not opened (limit, memory): its rejection said why */
	s->resuming = 1;
	s->resume_after = after;
	daemon_log(LOG_NOTICE, "stream %s: resumed by its feeder after a restart (its last frame "
		   "before was seq %llu)", s->name, (unsigned long long)after);
}

void daemon_restart_first_frame(server *sv, dstream *s, uint64_t seq)
{
	s->resuming = 0;
	uint64_t lost = seq > s->resume_after + 1 ? seq - s->resume_after - 1 : 0;
	s->restart_lost += lost;
	witem *it = calloc(1, sizeof(*it));
	if (!it) {
		daemon_log(LOG_ERR, "stream %s: out of memory for the restart event", s->name);
		return;
	}
	it->kind = W_REJECT;
	it->s = s;
	it->t_ingest = daemon_now();
	it->seq = seq;
	it->lost_after = s->resume_after;
	snprintf(it->why, sizeof(it->why), "restart");
	if (lost)
		snprintf(it->detail, sizeof(it->detail), "daemon restarted: %llu frame(s) lost, seq "
			 "%llu..%llu", (unsigned long long)lost,
			 (unsigned long long)s->resume_after + 1, (unsigned long long)seq - 1);
	else
		snprintf(it->detail, sizeof(it->detail), "daemon restarted: no frame lost");
	daemon_log(LOG_NOTICE, "stream %s: %s", s->name, it->detail);
	server_send_item(sv, s->worker, it);
}
