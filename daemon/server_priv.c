/* daemon/server_priv.c — the bottom of the I/O thread's three files (server_priv.h): the stream
 * lookup and the queueing of an item to the thread that runs its stream. server.c (the loop),
 * server_out.c (publishing) and server_ctl.c (control) call down into it; it calls none of them.
 */
#include <errno.h>
#include <string.h>
#include <zmq.h>

#include "daemon/log.h"
#include "daemon/server_priv.h"

dstream *server_find(server *sv, const char *name)
{
	for (size_t i = 0; i < sv->n_streams; i++)
		if (!sv->streams[i]->closing && strcmp(sv->streams[i]->name, name) == 0)
			return sv->streams[i];
	return NULL;
}

int server_flush_pending(server *sv, int w, int flags)
{
	while (sv->pending[w]) {
		void *p = sv->pending[w];
		if (zmq_send(sv->work[w], &p, sizeof(p), flags) == sizeof(p))
			sv->pending[w] = NULL;
		else if ((flags & ZMQ_DONTWAIT) || zmq_errno() != EINTR)
			return -1;
	}
	return 0;
}

int server_send_item(server *sv, int w, witem *it)
{
	if (it && it->s && it->s->releasing) {
		/* its worker is letting go of it: the item waits for WO_RELEASED, in order */
		it->next = NULL;
		if (it->s->held_tail)
			it->s->held_tail->next = it;
		else
			it->s->held = it;
		it->s->held_tail = it;
		return 0;
	}
	if (w == WORKER_IO) {
		worker_exec_handle(sv->io_exec, it);
		witem_free(&it);
		return 0;
	}
	/* Order matters: queue behind the pending one by waiting for it. */
	server_flush_pending(sv, w, 0);
	if (zmq_send(sv->work[w], &it, sizeof(it), ZMQ_DONTWAIT) == sizeof(it))
		return 0;
	if (zmq_errno() == EAGAIN) {
		sv->pending[w] = it;
		return 0;
	}
	daemon_log(LOG_ERR, "worker %d: queue: %s", w, zmq_strerror(zmq_errno()));
	witem_free(&it);
	return -1;
}
