/* daemon/stream.c — the small shared pieces of stream.h: config snapshots, work items and their
 * pool. */
#include "daemon/stream.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

struct witem_pool {
	pthread_mutex_t lock;
	witem *idle;                  /* a stack of idle items, linked by next */
	size_t n_idle, keep;
};

cfgref *cfgref_new(void)
{
	cfgref *c = calloc(1, sizeof(*c));
	if (!c)
		return NULL;
	atomic_init(&c->refs, 1);
	proto_config_defaults(&c->cfg);
	return c;
}

cfgref *cfgref_get(cfgref *c)
{
	if (c)
		atomic_fetch_add(&c->refs, 1);
	return c;
}

void cfgref_put(cfgref **cp)
{
	if (!cp || !*cp)
		return;
	if (atomic_fetch_sub(&(*cp)->refs, 1) == 1) {
		proto_config_free(&(*cp)->cfg);
		free(*cp);
	}
	*cp = NULL;
}

void witem_free(witem **itp)
{
	if (!itp || !*itp)
		return;
	witem *it = *itp;
	proto_stream_desc_destroy(&it->desc);
	cfgref_put(&it->cfg);
	free(it->want);
	json_decref(it->ctl);
	if (it->has_raw) {
		if (it->raw_acct)
			atomic_fetch_sub(it->raw_acct, zmq_msg_size(&it->raw));
		zmq_msg_close(&it->raw);
	}
	it->has_raw = 0;
	it->raw_acct = NULL;
	it->desc = NULL;
	it->cfg = NULL;
	it->want = NULL;
	it->ctl = NULL;
	*itp = NULL;
	witem_pool *p = it->pool;
	if (p) {
		pthread_mutex_lock(&p->lock);
		if (p->n_idle < p->keep) {
			it->next = p->idle;
			p->idle = it;
			p->n_idle++;
			it = NULL;
		}
		pthread_mutex_unlock(&p->lock);
	}
	if (it) {
		free(it->pos);
		free(it);
	}
}

witem_pool *witem_pool_create(size_t keep)
{
	witem_pool *p = calloc(1, sizeof(*p));
	if (!p)
		return NULL;
	if (pthread_mutex_init(&p->lock, NULL) != 0) {
		free(p);
		return NULL;
	}
	p->keep = keep;
	return p;
}

witem *witem_pool_frame(witem_pool *p, dstream *s, double t_ingest, size_t n_pos)
{
	witem *it = NULL;
	pthread_mutex_lock(&p->lock);
	if (p->idle) {
		it = p->idle;
		p->idle = it->next;
		p->n_idle--;
	}
	pthread_mutex_unlock(&p->lock);
	double *pos = it ? it->pos : NULL;
	size_t cap = it ? it->pos_cap : 0;
	if (!it && !(it = malloc(sizeof(*it))))
		return NULL;
	memset(it, 0, sizeof(*it));
	it->pool = p;
	if (cap < n_pos) {
		free(pos);
		cap = n_pos ? n_pos : 1;
		pos = malloc(cap * sizeof(double));
		if (!pos) {
			witem_free(&it); /* back to the pool, without a buffer */
			return NULL;
		}
	}
	it->kind = W_FRAME;
	it->s = s;
	it->t_ingest = t_ingest;
	it->pos = pos;
	it->pos_cap = cap;
	return it;
}

void witem_pool_destroy(witem_pool **pp)
{
	witem_pool *p = pp ? *pp : NULL;
	if (!p)
		return;
	*pp = NULL;
	for (witem *it = p->idle, *next; it; it = next) {
		next = it->next;
		free(it->pos);
		free(it);
	}
	pthread_mutex_destroy(&p->lock);
	free(p);
}
