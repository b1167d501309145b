/* daemon/stream.c — the small shared pieces of stream.h: config snapshots, work items, clock. */
#include "daemon/stream.h"

#include <stdlib.h>
#include <time.h>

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
	free(it->pos);
	cfgref_put(&it->cfg);
	free(it->want);
	json_decref(it->ctl);
	free(it);
	*itp = NULL;
}
