/* client/clean/clean_corpus.c — see clean_corpus.h. The parent forks one child per file, at most
 * jobs at a time, and polls one pipe per child: the child sends progress ticks and, at the end,
 * one result record (its rc, counts and what it printed on stderr, which it captured in a memfd),
 * each one fixed-size write below PIPE_BUF so it arrives whole. The end of a pipe is the end of
 * its child: the parent reaps it and removes OUTPUT.tmp.PID, which is gone already unless the
 * child died mid-file. The parent alone draws the progress bar and writes the summary.
 */
#include "client/clean/clean_corpus.h"

#include <errno.h>
#include <limits.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "client/clean/clean_summary.h"
#include "client/clean/clean_walk.h"
#include "client/common/cli.h"

#define MSG_TICK 1
#define MSG_DONE 2
#define MSG_TEXT 3600
#define PATH_CAP 4352

typedef struct corpus_msg {
	uint32_t kind;
	int32_t rc;
	uint64_t frames, markers, gaps;
	double seconds;
	uint32_t textlen;
	char text[MSG_TEXT];        /* the child's stderr (its last MSG_TEXT - 1 bytes) */
} corpus_msg;

_Static_assert(sizeof(corpus_msg) <= PIPE_BUF, "one write, one message");

typedef struct slot {
	pid_t pid;                  /* 0 = free */
	int fd;
	size_t item;
	uint64_t live_frames;       /* from ticks */
	int have_result;
	corpus_msg res;
} slot;

typedef struct run {
	const clean_corpus_opts *o;
	clean_walk w;
	clean_summary sum, prev;
	slot *slots;
	struct pollfd *pfd;
	size_t done, failed, skipped, ok;
	uint64_t frames_done;
	off_t bytes_total, bytes_done, bytes_worked;
	double t0, last_draw;
	int bar;                    /* draw the progress bar */
	int bar_shown;
} run;

int clean_corpus_cpus(void)
{
	cpu_set_t set;
	if (sched_getaffinity(0, sizeof(set), &set) == 0 && CPU_COUNT(&set) > 0)
		return CPU_COUNT(&set);
	long n = sysconf(_SC_NPROCESSORS_ONLN);
	return n > 0 ? (int)n : 1;
}

static int write_full(int fd, const void *p, size_t n)
{
	const char *c = p;
	while (n) {
		ssize_t w = write(fd, c, n);
		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0)
			return -1;
		c += w;
		n -= (size_t)w;
	}
	return 0;
}

/* ---- the child ---- */

typedef struct child_ctx {
	int fd;
	double last;
} child_ctx;

static void child_tick(void *ud, uint64_t frames)
{
	child_ctx *c = ud;
	double now = cli_now();
	if (now - c->last < 0.25)
		return;
	c->last = now;
	corpus_msg m;
	memset(&m, 0, sizeof(m));
	m.kind = MSG_TICK;
	m.frames = frames;
	write_full(c->fd, &m, sizeof(m));
}

static int make_parent_dir(const char *path)
{
	char d[PATH_CAP], bad[PATH_CAP];
	snprintf(d, sizeof(d), "%s", path);
	char *sl = strrchr(d, '/');
	if (!sl || sl == d)
		return 0;
	*sl = '\0';
	int r = cli_mkdir_p(d, bad, sizeof(bad));
	if (r < 0)
		fprintf(stderr, "%s: cannot create directory '%s': %s\n", "mocap-clean", bad,
			strerror(-r));
	return r;
}

static _Noreturn void child_main(const clean_corpus_opts *o, const char *in, const char *out,
				 int fd)
{
	signal(SIGINT, SIG_DFL);
	signal(SIGTERM, SIG_DFL);
	if (cli_stop)
		_exit(1);
	int efd = memfd_create("mocap-clean-stderr", 0);
	if (efd >= 0)
		dup2(efd, 2);
	child_ctx cc = { .fd = fd, .last = cli_now() };
	clean_file_stats st = { .tick = child_tick, .tick_ud = &cc };
	double t0 = cli_now();
	int rc = make_parent_dir(out) < 0 ? 1 : o->clean(o->clean_ud, in, out, &st);
	corpus_msg m;
	memset(&m, 0, sizeof(m));
	m.kind = MSG_DONE;
	m.rc = rc;
	m.frames = st.frames;
	m.markers = st.markers;
	m.gaps = st.gaps_filled;
	m.seconds = cli_now() - t0;
	fflush(stderr);
	/* the end of what it printed (the error is its last line) */
	off_t size = efd >= 0 ? lseek(efd, 0, SEEK_END) : -1;
	off_t from = size > MSG_TEXT - 1 ? size - (MSG_TEXT - 1) : 0;
	if (size >= 0 && lseek(efd, from, SEEK_SET) == from) {
		ssize_t r, k = 0;
		while (k < MSG_TEXT - 1 && (r = read(efd, m.text + k, (size_t)(MSG_TEXT - 1 - k))) > 0)
			k += r;
		m.textlen = (uint32_t)k;
	}
	write_full(fd, &m, sizeof(m));
	_exit(rc ? 1 : 0);
}

/* ---- the parent ---- */

static void bar_clear(run *r)
{
	if (r->bar_shown) {
		fprintf(stderr, "\r%*s\r", 100, "");
		r->bar_shown = 0;
	}
}

static void human(char *b, size_t n, double v)
{
	if (v >= 1e9)
		snprintf(b, n, "%.2fG", v / 1e9);
	else if (v >= 1e6)
		snprintf(b, n, "%.2fM", v / 1e6);
	else if (v >= 1e4)
		snprintf(b, n, "%.1fk", v / 1e3);
	else
		snprintf(b, n, "%.0f", v);
}

static void bar_draw(run *r, size_t running, int force)
{
	double now = cli_now();
	if (!r->bar || (!force && now - r->last_draw < 0.2))
		return;
	r->last_draw = now;
	uint64_t frames = r->frames_done;
	for (size_t i = 0; i < (size_t)r->o->jobs; i++)
		if (r->slots[i].pid)
			frames += r->slots[i].live_frames;
	double el = now - r->t0;
	double frac = r->bytes_total > 0 ? (double)r->bytes_done / (double)r->bytes_total :
		      (r->w.n ? (double)r->done / (double)r->w.n : 1);
	char bar[21], fr[16], rate[16], eta[64];
	int fill = (int)(frac * 20 + 0.5);
	for (int i = 0; i < 20; i++)
		bar[i] = i < fill ? '#' : '.';
	bar[20] = '\0';
	human(fr, sizeof(fr), (double)frames);
	human(rate, sizeof(rate), el > 0 ? (double)frames / el : 0);
	if (r->bytes_worked > 0 && r->bytes_total > r->bytes_done) {
		double left = el * (double)(r->bytes_total - r->bytes_done) / (double)r->bytes_worked;
		long s = (long)(left + 0.5);
		snprintf(eta, sizeof(eta), "ETA %ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
	} else if (r->bytes_total > 0 && r->bytes_done >= r->bytes_total) {
		snprintf(eta, sizeof(eta), "done");
	} else {
		snprintf(eta, sizeof(eta), "ETA --:--:--");
	}
	fprintf(stderr, "\r[%s] %zu/%zu files (%zu running), %s frames, %s frames/s, %s ", bar,
		r->done, r->w.n, running, fr, rate, eta);
	r->bar_shown = 1;
}

/* The line of the child's stderr that says why it failed: the last that is no warning, without
 * the program's prefix. */
static void error_line(const char *text, const char *prog, char *out, size_t len)
{
	out[0] = '\0';
	const char *p = text;
	size_t pl = strlen(prog);
	while (*p) {
		const char *e = strchr(p, '\n');
		size_t l = e ? (size_t)(e - p) : strlen(p);
		const char *s = p;
		if (l > pl + 2 && strncmp(s, prog, pl) == 0 && s[pl] == ':' && s[pl + 1] == ' ') {
			s += pl + 2;
			l -= pl + 2;
		}
		if (l && !(l >= 8 && strncmp(s, "warning:", 8) == 0)) {
			size_t n = l < len - 1 ? l : len - 1;
			memcpy(out, s, n);
			out[n] = '\0';
		}
		p += (e ? (size_t)(e - p) + 1 : strlen(p));
	}
}

static int add_row(run *r, size_t item, const char *status, const corpus_msg *m,
		   const char *error)
{
	const clean_walk_item *it = &r->w.items[item];
	char fr[24] = "", mk[24] = "", gp[24] = "", sec[32] = "";
	const char *f[CLEAN_SUMMARY_NCOL] = { it->input, it->rel, fr, mk, gp, sec, status, error };
	if (m) {
		snprintf(fr, sizeof(fr), "%llu", (unsigned long long)m->frames);
		snprintf(mk, sizeof(mk), "%llu", (unsigned long long)m->markers);
		snprintf(gp, sizeof(gp), "%llu", (unsigned long long)m->gaps);
		snprintf(sec, sizeof(sec), "%.3f", m->seconds);
	} else {
		const clean_summary_row *p = clean_summary_find(&r->prev, it->rel);
		for (int k = CLEAN_SUMMARY_FRAMES; p && k <= CLEAN_SUMMARY_SECONDS; k++)
			f[k] = p->f[k];
	}
	return clean_summary_add(&r->sum, f);
}

static int newer(const struct timespec *a, const struct timespec *b)
{
	return a->tv_sec > b->tv_sec || (a->tv_sec == b->tv_sec && a->tv_nsec > b->tv_nsec);
}

/* 1 when out exists and is newer than in and the config. */
static int up_to_date(const char *in, const char *out, const char *config)
{
	struct stat so, si, sc;
	if (stat(out, &so) != 0 || stat(in, &si) != 0 || !newer(&so.st_mtim, &si.st_mtim))
		return 0;
	return !config || (stat(config, &sc) == 0 && newer(&so.st_mtim, &sc.st_mtim));
}

static void out_path(const run *r, size_t item, char *buf, size_t len)
{
	snprintf(buf, len, "%s/%s", r->o->outdir, r->w.items[item].rel);
}

/* A child's pipe ended: reap it, remove its temporary, record the file. */
static void finish_slot(run *r, slot *s)
{
	int status = 0;
	while (waitpid(s->pid, &status, 0) < 0 && errno == EINTR)
		;
	char out[PATH_CAP], tmp[PATH_CAP + 32];
	out_path(r, s->item, out, sizeof(out));
	snprintf(tmp, sizeof(tmp), "%s.tmp.%ld", out, (long)s->pid);
	unlink(tmp);
	/* Ctrl-C on a terminal reaches the whole process group: a worker dead of SIGINT is the
	 * user's interruption even when the parent's own signal has not been seen yet */
	if (!s->have_result && WIFSIGNALED(status) && WTERMSIG(status) == SIGINT)
		cli_stop = 1;
	const char *prog = r->o->prog;
	const clean_walk_item *it = &r->w.items[s->item];
	char why[600];
	int ok = s->have_result && s->res.rc == 0;
	if (s->have_result && s->res.textlen) {
		bar_clear(r);
		fwrite(s->res.text, 1, s->res.textlen, stderr);
		if (s->res.text[s->res.textlen - 1] != '\n')
			fputc('\n', stderr);
	}
	if (s->have_result) {
		error_line(s->res.text, prog, why, sizeof(why));
		if (!ok && !why[0])
			snprintf(why, sizeof(why), "failed");
	} else if (WIFSIGNALED(status)) {
		snprintf(why, sizeof(why), "%s: killed by signal %d (%s)", it->input, WTERMSIG(status),
			 strsignal(WTERMSIG(status)));
	} else {
		snprintf(why, sizeof(why), "%s: the worker ended without a result (status %d)",
			 it->input, WIFEXITED(status) ? WEXITSTATUS(status) : -1);
	}
	if (!s->have_result && !cli_stop) {
		bar_clear(r);
		fprintf(stderr, "%s: %s\n", prog, why);
	}
	/* interrupted children are not files that finished: no row */
	if (s->have_result || !cli_stop) {
		if (add_row(r, s->item, ok ? "ok" : "failed", s->have_result ? &s->res : NULL,
			    ok ? "" : why) < 0)
			fprintf(stderr, "%s: out of memory\n", prog);
		r->done++;
		r->bytes_done += it->bytes;
		r->bytes_worked += it->bytes;
		if (ok) {
			r->ok++;
			r->frames_done += s->res.frames;
		} else {
			r->failed++;
		}
	}
	close(s->fd);
	memset(s, 0, sizeof(*s));
	s->fd = -1;
}

/* Read what one child sent; finish it at the end of its pipe. */
static void read_slot(run *r, slot *s)
{
	corpus_msg m;
	size_t got = 0;
	while (got < sizeof(m)) {
		ssize_t n = read(s->fd, (char *)&m + got, sizeof(m) - got);
		if (n < 0 && errno == EINTR)
			continue;
		if (n <= 0)
			break;
		got += (size_t)n;
	}
	if (got < sizeof(m)) {
		finish_slot(r, s);
		return;
	}
	if (m.kind == MSG_TICK) {
		s->live_frames = m.frames;
	} else if (m.kind == MSG_DONE) {
		if (m.textlen >= MSG_TEXT)
			m.textlen = MSG_TEXT - 1;
		m.text[m.textlen] = '\0';
		s->res = m;
		s->have_result = 1;
	}
}

static int start_child(run *r, slot *s, size_t item)
{
	char out[PATH_CAP];
	out_path(r, item, out, sizeof(out));
	int p[2];
	if (pipe(p) != 0)
		return -errno;
	fflush(stdout);
	fflush(stderr);
	pid_t pid = fork();
	if (pid < 0) {
		int e = errno;
		close(p[0]);
		close(p[1]);
		return -e;
	}
	if (pid == 0) {
		close(p[0]);
		child_main(r->o, r->w.items[item].input, out, p[1]);
	}
	close(p[1]);
	s->pid = pid;
	s->fd = p[0];
	s->item = item;
	s->live_frames = 0;
	s->have_result = 0;
	return 0;
}

static int make_list(run *r)
{
	const clean_corpus_opts *o = r->o;
	char err[1200] = "";
	int rc = 0;
	clean_walk_init(&r->w, o->ext, o->outdir);
	for (size_t i = 0; rc == 0 && i < o->n_args; i++)
		rc = clean_walk_add_arg(&r->w, o->args[i], err, sizeof(err));
	if (rc == 0 && o->manifest)
		rc = clean_walk_add_manifest(&r->w, o->manifest, err, sizeof(err));
	if (rc == 0)
		rc = clean_walk_finish(&r->w, err, sizeof(err));
	if (rc < 0) {
		fprintf(stderr, "%s: %s\n", o->prog, err);
		return -1;
	}
	size_t ol = strlen(o->outdir);
	for (size_t i = 0; i < r->w.n; i++)
		if (ol + strlen(r->w.items[i].rel) + 2 + 40 > PATH_CAP) {
			fprintf(stderr, "%s: %s: its output path under %s is too long\n", o->prog,
				r->w.items[i].input, o->outdir);
			return -1;
		}
	if (o->shard_n > 0)
		clean_walk_shard(&r->w, o->shard_k, o->shard_n);
	for (size_t i = 0; i < r->w.n; i++)
		r->bytes_total += r->w.items[i].bytes;
	return 0;
}

int clean_corpus_run(const clean_corpus_opts *o)
{
	run r;
	memset(&r, 0, sizeof(r));
	r.o = o;
	char bad[PATH_CAP], sumpath[PATH_CAP + 64], err[1200];
	int rc = 0;
	if (make_list(&r) < 0) {
		clean_walk_free(&r.w);
		return 1;
	}
	int mr = cli_mkdir_p(o->outdir, bad, sizeof(bad));
	if (mr < 0) {
		fprintf(stderr, "%s: -o %s: cannot create directory '%s': %s\n", o->prog, o->outdir, bad,
			strerror(-mr));
		clean_walk_free(&r.w);
		return 1;
	}
	if (o->shard_n > 0)
		snprintf(sumpath, sizeof(sumpath), "%s/" CLEAN_SUMMARY_SHARD_FMT, o->outdir, o->shard_k,
			 o->shard_n);
	else
		snprintf(sumpath, sizeof(sumpath), "%s/" CLEAN_SUMMARY_NAME, o->outdir);
	if (access(sumpath, F_OK) == 0 && clean_summary_read(&r.prev, sumpath, err, sizeof(err)) < 0)
		clean_summary_free(&r.prev); /* a damaged old summary: start afresh */
	clean_summary_sort(&r.prev);
	r.slots = calloc((size_t)o->jobs, sizeof(*r.slots));
	r.pfd = calloc((size_t)o->jobs, sizeof(*r.pfd));
	if (!r.slots || !r.pfd) {
		fprintf(stderr, "%s: out of memory\n", o->prog);
		rc = 1;
		goto out;
	}
	r.bar = !o->quiet && isatty(2);
	r.t0 = cli_now();
	cli_stop_on_signals();
	size_t next = 0, running = 0;
	for (;;) {
		while (!cli_stop && running < (size_t)o->jobs && next < r.w.n) {
			size_t it = next++;
			char out[PATH_CAP];
			out_path(&r, it, out, sizeof(out));
			if (!o->force && up_to_date(r.w.items[it].input, out, o->config)) {
				add_row(&r, it, "skipped", NULL, "");
				r.done++;
				r.skipped++;
				r.bytes_done += r.w.items[it].bytes;
				continue;
			}
			slot *s = NULL;
			for (int k = 0; k < o->jobs && !s; k++)
				if (!r.slots[k].pid)
					s = &r.slots[k];
			int sr = start_child(&r, s, it);
			if (sr < 0) {
				bar_clear(&r);
				fprintf(stderr, "%s: cannot start a worker: %s\n", o->prog, strerror(-sr));
				next--;
				if (running == 0) {
					rc = 1;
					goto stop;
				}
				break;
			}
			running++;
		}
		if (running == 0)
			break;
		size_t np = 0;
		slot *which[1024];
		for (int k = 0; k < o->jobs && np < 1024; k++)
			if (r.slots[k].pid) {
				r.pfd[np] = (struct pollfd){ .fd = r.slots[k].fd, .events = POLLIN };
				which[np++] = &r.slots[k];
			}
		int pr = poll(r.pfd, np, 200);
		if (cli_stop)
			break;
		for (size_t i = 0; pr > 0 && i < np; i++)
			if (r.pfd[i].revents) {
				read_slot(&r, which[i]);
				if (!which[i]->pid)
					running--;
			}
		bar_draw(&r, running, 0);
	}
stop:
	if (cli_stop) {
		for (int k = 0; k < o->jobs; k++)
			if (r.slots[k].pid)
				kill(r.slots[k].pid, SIGTERM);
		for (int k = 0; k < o->jobs; k++)
			while (r.slots[k].pid)
				read_slot(&r, &r.slots[k]);
	}
	bar_draw(&r, 0, 1);
	bar_clear(&r);
	clean_summary_sort(&r.sum);
	if (clean_summary_write(&r.sum, sumpath, err, sizeof(err)) < 0) {
		fprintf(stderr, "%s: summary: %s\n", o->prog, err);
		rc = 1;
	}
	if (r.failed) {
		fprintf(stderr, "%s: %zu of %zu files failed:\n", o->prog, r.failed, r.w.n);
		for (size_t i = 0; i < r.sum.n; i++)
			if (strcmp(r.sum.rows[i].f[CLEAN_SUMMARY_STATUS], "failed") == 0)
				clean_summary_print_failure(stderr, &r.sum.rows[i]);
		rc = 1;
	}
	if (cli_stop) {
		fprintf(stderr, "%s: interrupted: %zu of %zu files done (run again to resume)\n",
			o->prog, r.done, r.w.n);
		rc = 1;
	} else if (!o->quiet) {
		fprintf(stderr, "%s: %zu files: %zu cleaned, %zu up to date, %zu failed (%.1f s); summary %s\n",
			o->prog, r.w.n, r.ok, r.skipped, r.failed, cli_now() - r.t0, sumpath);
	}
out:
	free(r.slots);
	free(r.pfd);
	clean_summary_free(&r.sum);
	clean_summary_free(&r.prev);
	clean_walk_free(&r.w);
	return rc;
}
