/* client/common/cli_readahead.c — a reader's frames read ahead on a second thread (cli_readahead.h).
 *
 * A ring of CLI_READAHEAD_BLOCKS blocks. The reading thread fills the block at head (up to
 * per_block frames, or fewer when the file ends or fails: the block then carries that status
 * and the thread ends) and hands it over; the caller takes frames from the block at tail and
 * gives it back when it asks for the frame after its last. Both wait on a condition variable only
 * when the ring is full or empty. */
#include "client/common/cli_readahead.h"

#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct feed_block {
	double *pos; /* per_block * stride */
	double *t;   /* per_block */
	size_t n;    /* frames in it */
	int status;  /* after its frames: 1 more follow, 0 the end, < 0 err */
	fmt_error err;
} feed_block;

struct cli_readahead {
	fmt_reader *r;
	size_t stride, per_block;
	int threaded;
	/* the caller's side */
	double *one; /* without the thread: the frame */
	feed_block *cur;
	size_t ci;
	int done, done_rc;
	fmt_error done_err;
	/* shared */
	feed_block blk[CLI_READAHEAD_BLOCKS];
	size_t head, tail; /* blocks handed over: head - tail (under mu) */
	atomic_int stop;
	pthread_mutex_t mu;
	pthread_cond_t filled, freed;
	pthread_t th; /* running when threaded */
};

static void *feed_main(void *arg)
{
	cli_readahead *f = arg;
	for (;;) {
		pthread_mutex_lock(&f->mu);
		while (f->head - f->tail == CLI_READAHEAD_BLOCKS && !atomic_load(&f->stop))
			pthread_cond_wait(&f->freed, &f->mu);
		feed_block *b = &f->blk[f->head % CLI_READAHEAD_BLOCKS];
		pthread_mutex_unlock(&f->mu);
		if (atomic_load(&f->stop))
			break;
		b->n = 0;
		b->status = 1;
		while (b->n < f->per_block && !atomic_load_explicit(&f->stop, memory_order_relaxed)) {
			int k = fmt_reader_next(f->r, b->pos + b->n * f->stride, &b->t[b->n], &b->err);
			if (k <= 0) {
				b->status = k;
				break;
			}
			b->n++;
		}
		pthread_mutex_lock(&f->mu);
		f->head++;
		pthread_cond_signal(&f->filled);
		pthread_mutex_unlock(&f->mu);
		if (b->status <= 0)
			break;
	}
	return NULL;
}

static int feed_wanted(int threaded)
{
	if (!threaded)
		return 0;
	const char *e = getenv("MOCAP_READ_AHEAD");
	if (e && strcmp(e, "off") == 0)
		return 0;
	return sysconf(_SC_NPROCESSORS_ONLN) > 1;
}

static void free_blocks(cli_readahead *f)
{
	for (int i = 0; i < CLI_READAHEAD_BLOCKS; i++) {
		free(f->blk[i].pos);
		free(f->blk[i].t);
		f->blk[i].pos = f->blk[i].t = NULL;
	}
}

/* The ring and the reading thread: 0, or < 0 with nothing left allocated or started. */
static int start_thread(cli_readahead *f)
{
	size_t per = CLI_READAHEAD_BLOCK_BYTES / (f->stride * sizeof(double));
	f->per_block = per < 1 ? 1 : per > 1024 ? 1024 : per;
	for (int i = 0; i < CLI_READAHEAD_BLOCKS; i++) {
		f->blk[i].pos = malloc(f->per_block * f->stride * sizeof(double));
		f->blk[i].t = malloc(f->per_block * sizeof(double));
		if (!f->blk[i].pos || !f->blk[i].t) {
			free_blocks(f);
			return -ENOMEM;
		}
	}
	pthread_mutex_init(&f->mu, NULL);
	pthread_cond_init(&f->filled, NULL);
	pthread_cond_init(&f->freed, NULL);
	int e = pthread_create(&f->th, NULL, feed_main, f);
	if (e) {
		pthread_cond_destroy(&f->filled);
		pthread_cond_destroy(&f->freed);
		pthread_mutex_destroy(&f->mu);
		free_blocks(f);
		return -e;
	}
	return 0;
}

int cli_readahead_create(cli_readahead **out, fmt_reader *r, int threaded)
{
	*out = NULL;
	cli_readahead *f = calloc(1, sizeof(*f));
	if (!f)
		return -ENOMEM;
	size_t n = fmt_reader_info(r)->n_markers;
	f->r = r;
	f->stride = 3 * (n ? n : 1);
	atomic_init(&f->stop, 0);
	/* no thread (or no memory for the ring): read in the caller's thread */
	f->threaded = feed_wanted(threaded) && start_thread(f) == 0;
	if (!f->threaded && !(f->one = malloc(f->stride * sizeof(double)))) {
		free(f);
		return -ENOMEM;
	}
	*out = f;
	return 0;
}

static int feed_end(cli_readahead *f, int rc, const fmt_error *err)
{
	f->done = 1;
	f->done_rc = rc;
	if (rc < 0)
		f->done_err = *err;
	return rc;
}

int cli_readahead_next(cli_readahead *f, const double **pos, double *t, fmt_error *err)
{
	if (f->done) {
		if (f->done_rc < 0)
			*err = f->done_err;
		return f->done_rc;
	}
	if (!f->threaded) {
		int k = fmt_reader_next(f->r, f->one, t, err);
		if (k <= 0)
			return feed_end(f, k, err);
		*pos = f->one;
		return 1;
	}
	for (;;) {
		feed_block *b = f->cur;
		if (b && f->ci < b->n) {
			*pos = b->pos + f->ci * f->stride;
			*t = b->t[f->ci];
			f->ci++;
			return 1;
		}
		if (b) {
			if (b->status <= 0) {
				if (b->status < 0)
					*err = b->err;
				return feed_end(f, b->status, &b->err);
			}
			pthread_mutex_lock(&f->mu);
			f->tail++;
			pthread_cond_signal(&f->freed);
			pthread_mutex_unlock(&f->mu);
			f->cur = NULL;
		}
		pthread_mutex_lock(&f->mu);
		while (f->head == f->tail)
			pthread_cond_wait(&f->filled, &f->mu);
		f->cur = &f->blk[f->tail % CLI_READAHEAD_BLOCKS];
		pthread_mutex_unlock(&f->mu);
		f->ci = 0;
	}
}

int cli_readahead_threaded(const cli_readahead *f)
{
	return f->threaded;
}

void cli_readahead_destroy(cli_readahead **fp)
{
	cli_readahead *f = fp ? *fp : NULL;
	if (!f)
		return;
	if (f->threaded) {
		atomic_store(&f->stop, 1);
		pthread_mutex_lock(&f->mu);
		pthread_cond_broadcast(&f->freed);
		pthread_mutex_unlock(&f->mu);
		pthread_join(f->th, NULL);
		pthread_cond_destroy(&f->filled);
		pthread_cond_destroy(&f->freed);
		pthread_mutex_destroy(&f->mu);
	}
	free_blocks(f);
	free(f->one);
	free(f);
	*fp = NULL;
}
