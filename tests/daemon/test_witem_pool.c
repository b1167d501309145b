/* tests/daemon/test_witem_pool.c — the frame-item pool (daemon/stream.h): freed items come back
 * (no allocation once warm), the pool keeps at most `keep` idle items, an empty pool falls back
 * to fresh items, a larger stream grows a reused item's buffer, and items freed on another
 * thread return as well. Failures are counted and printed; exit 1 on any. */
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "daemon/stream.h"

static int fails;

#define CHECK(c)                                                                    \
	do {                                                                        \
		if (!(c)) {                                                         \
			fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #c); \
			fails++;                                                    \
		}                                                                   \
	} while (0)

static void *free_on_thread(void *arg)
{
	witem **its = arg;
	for (int i = 0; i < 4; i++)
		witem_free(&its[i]);
	return NULL;
}

int main(void)
{
	dstream s;
	memset(&s, 0, sizeof(s));
	witem_pool *p = witem_pool_create(2);
	CHECK(p != NULL);
	/* empty pool: three fresh items, all distinct, zeroed but for the frame fields */
	witem *a = witem_pool_frame(p, &s, 1.5, 6), *b = witem_pool_frame(p, &s, 2, 6),
	      *c = witem_pool_frame(p, &s, 3, 6);
	CHECK(a && b && c && a != b && b != c && a != c);
	CHECK(a->kind == W_FRAME && a->s == &s && a->t_ingest == 1.5 && a->pos && a->pos_cap >= 6);
	CHECK(!a->desc && !a->cfg && !a->want && !a->ctl && !a->next && a->seq == 0);
	for (int i = 0; i < 6; i++)
		a->pos[i] = i;
	a->seq = 42;
	snprintf(a->detail, sizeof(a->detail), "x");
	witem *olda = a, *oldb = b;
	double *posa = a->pos;
	/* keep = 2: the third freed item is really freed (ASan sees any leak or double free) */
	witem_free(&a);
	witem_free(&b);
	witem_free(&c);
	CHECK(!a && !b && !c);
	/* warm pool: the same items come back (last freed first), reset, same buffers */
	witem *d = witem_pool_frame(p, &s, 4, 6), *e = witem_pool_frame(p, &s, 5, 6);
	CHECK(d == oldb && e == olda);
	CHECK(e->pos == posa && e->seq == 0 && e->detail[0] == 0 && e->t_ingest == 5);
	/* exhausted again: a fresh one */
	witem *f = witem_pool_frame(p, &s, 6, 6);
	CHECK(f && f != d && f != e);
	witem_free(&d);
	/* a larger stream: the reused item's buffer grows */
	witem *g = witem_pool_frame(p, &s, 7, 3000);
	CHECK(g == oldb && g->pos_cap >= 3000);
	for (int i = 0; i < 3000; i++)
		g->pos[i] = i;
	witem_free(&g);
	witem_free(&e);
	witem_free(&f);
	/* freed on another thread: they come back to this one */
	witem *its[4];
	for (int i = 0; i < 4; i++)
		its[i] = witem_pool_frame(p, &s, 8, 9);
	witem *second = its[1];
	pthread_t th;
	CHECK(pthread_create(&th, NULL, free_on_thread, its) == 0);
	pthread_join(th, NULL);
	witem *h = witem_pool_frame(p, &s, 9, 9);
	/* that thread returned its[0] and its[1] (keep = 2) and freed the others: its[1] is on top */
	CHECK(h == second);
	witem_free(&h);
	witem_free(NULL);
	witem_pool_destroy(&p);
	CHECK(p == NULL);
	witem_pool_destroy(&p);
	if (fails)
		fprintf(stderr, "witem_pool: %d check(s) failed\n", fails);
	else
		printf("witem_pool: all checks passed\n");
	return fails ? 1 : 0;
}
