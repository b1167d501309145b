/* client/sub/sub_topics.c — per-topic counters, stream end tracking and a top-level JSON field scanner
 * for mocap-sub (see sub_topics.h). Topics live in an open-addressing hash table (FNV-1a, linear
 * probing, grown at 50% load), so a recorder with thousands of spectrum topics stays O(1) per
 * message; allocation happens only when a topic or stream is seen for the first time.
 */
#include "client/sub/sub_topics.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

typedef struct topic_ent {
	char *name;          /* owned, NUL-terminated; NULL = empty slot */
	size_t len;
	int64_t last_n;      /* last counter seen, -1 before any */
	uint64_t received;
	uint64_t missed;
} topic_ent;

typedef struct stream_ent {
	char *name;          /* owned */
	size_t len;
	bool ended;
} stream_ent;

struct sub_topics {
	topic_ent *tab;      /* cap slots */
	size_t cap;          /* power of two */
	size_t used;
	uint64_t received;
	stream_ent *streams;
	size_t n_streams, cap_streams;
};

static uint64_t hash(const char *s, size_t n)
{
	uint64_t h = 1469598103934665603ULL;
	for (size_t i = 0; i < n; i++) {
		h ^= (unsigned char)s[i];
		h *= 1099511628211ULL;
	}
	return h;
}

sub_topics *sub_topics_create(void)
{
	sub_topics *t = calloc(1, sizeof(*t));
	if (!t)
		return NULL;
	t->cap = 64;
	t->tab = calloc(t->cap, sizeof(topic_ent));
	if (!t->tab) {
		free(t);
		return NULL;
	}
	return t;
}

void sub_topics_destroy(sub_topics **tp)
{
	if (!tp || !*tp)
		return;
	sub_topics *t = *tp;
	for (size_t i = 0; i < t->cap; i++)
		free(t->tab[i].name);
	free(t->tab);
	for (size_t i = 0; i < t->n_streams; i++)
		free(t->streams[i].name);
	free(t->streams);
	free(t);
	*tp = NULL;
}

static topic_ent *find_slot(topic_ent *tab, size_t cap, const char *s, size_t n)
{
	size_t i = (size_t)hash(s, n) & (cap - 1);
	while (tab[i].name && !(tab[i].len == n && memcmp(tab[i].name, s, n) == 0))
		i = (i + 1) & (cap - 1);
	return &tab[i];
}

static int grow(sub_topics *t)
{
	size_t cap = t->cap * 2;
	topic_ent *tab = calloc(cap, sizeof(topic_ent));
	if (!tab)
		return -ENOMEM;
	for (size_t i = 0; i < t->cap; i++)
		if (t->tab[i].name)
			*find_slot(tab, cap, t->tab[i].name, t->tab[i].len) = t->tab[i];
	free(t->tab);
	t->tab = tab;
	t->cap = cap;
	return 0;
}

int64_t sub_topics_note(sub_topics *t, const char *topic, size_t tlen, int64_t n)
{
	topic_ent *e = find_slot(t->tab, t->cap, topic, tlen);
	if (!e->name) {
		if (2 * (t->used + 1) > t->cap) {
			if (grow(t) < 0)
				return -ENOMEM;
			e = find_slot(t->tab, t->cap, topic, tlen);
		}
		e->name = malloc(tlen + 1);
		if (!e->name)
			return -ENOMEM;
		memcpy(e->name, topic, tlen);
		e->name[tlen] = 0;
		e->len = tlen;
		e->last_n = -1;
		t->used++;
	}
	int64_t miss = 0;
	e->received++;
	t->received++;
	if (n >= 0) {
		if (e->last_n >= 0 && n > e->last_n + 1)
			miss = n - e->last_n - 1;
		e->missed += (uint64_t)miss;
		e->last_n = n;
	}
	return miss;
}

static int cmp_ent(const void *a, const void *b)
{
	const topic_ent *x = *(const topic_ent *const *)a, *y = *(const topic_ent *const *)b;
	return strcmp(x->name, y->name);
}

uint64_t sub_topics_report(const sub_topics *t, FILE *f, const char *prog)
{
	uint64_t total = 0;
	size_t k = 0;
	const topic_ent **list = malloc((t->used ? t->used : 1) * sizeof(*list));
	for (size_t i = 0; i < t->cap; i++)
		if (t->tab[i].name && t->tab[i].missed) {
			total += t->tab[i].missed;
			if (list)
				list[k++] = &t->tab[i];
			else
				fprintf(f, "%s: %s: %llu of %llu messages missed\n", prog, t->tab[i].name,
					(unsigned long long)t->tab[i].missed,
					(unsigned long long)(t->tab[i].missed + t->tab[i].received));
		}
	if (list) {
		qsort(list, k, sizeof(*list), cmp_ent);
		for (size_t i = 0; i < k; i++)
			fprintf(f, "%s: %s: %llu of %llu messages missed\n", prog, list[i]->name,
				(unsigned long long)list[i]->missed,
				(unsigned long long)(list[i]->missed + list[i]->received));
	}
	free(list);
	return total;
}

uint64_t sub_topics_received(const sub_topics *t)
{
	return t->received;
}

static stream_ent *find_stream(const sub_topics *t, const char *s, size_t n)
{
	for (size_t i = 0; i < t->n_streams; i++)
		if (t->streams[i].len == n && memcmp(t->streams[i].name, s, n) == 0)
			return &t->streams[i];
	return NULL;
}

int sub_topics_stream_seen(sub_topics *t, const char *stream, size_t slen, bool restart)
{
	stream_ent *e = find_stream(t, stream, slen);
	if (e) {
		if (restart)
			e->ended = false;
		return 0;
	}
	if (t->n_streams == t->cap_streams) {
		size_t cap = t->cap_streams ? 2 * t->cap_streams : 8;
		stream_ent *ns = realloc(t->streams, cap * sizeof(*ns));
		if (!ns)
			return -ENOMEM;
		t->streams = ns;
		t->cap_streams = cap;
	}
	char *name = malloc(slen + 1);
	if (!name)
		return -ENOMEM;
	memcpy(name, stream, slen);
	name[slen] = 0;
	t->streams[t->n_streams++] = (stream_ent){ name, slen, false };
	return 0;
}

void sub_topics_stream_ended(sub_topics *t, const char *stream, size_t slen)
{
	stream_ent *e = find_stream(t, stream, slen);
	if (e)
		e->ended = true;
}

bool sub_topics_all_ended(const sub_topics *t)
{
	if (t->n_streams == 0)
		return false;
	for (size_t i = 0; i < t->n_streams; i++)
		if (!t->streams[i].ended)
			return false;
	return true;
}

bool sub_topic_stream(const char *topic, size_t tlen, const char **s, size_t *slen)
{
	const char *dot = memchr(topic, '.', tlen);
	if (!dot)
		return false;
	const char *b = dot + 1, *end = topic + tlen;
	const char *dot2 = memchr(b, '.', (size_t)(end - b));
	*s = b;
	*slen = (size_t)((dot2 ? dot2 : end) - b);
	return *slen > 0;
}

/* Skip one JSON value starting at p (whitespace already skipped); returns the byte after it, or
 * NULL on malformed text. Strings: escapes skipped; containers: nesting counted, strings inside
 * skipped as strings. Scalars: up to the next ',', '}', ']' or whitespace. */
static const char *skip_value(const char *p, const char *end)
{
	if (p >= end)
		return NULL;
	if (*p == '"') {
		for (p++; p < end; p++) {
			if (*p == '\\')
				p++;
			else if (*p == '"')
				return p + 1;
		}
		return NULL;
	}
	if (*p == '{' || *p == '[') {
		int depth = 0;
		for (; p < end; p++) {
			if (*p == '"') {
				p = skip_value(p, end);
				if (!p)
					return NULL;
				p--;
			} else if (*p == '{' || *p == '[') {
				depth++;
			} else if (*p == '}' || *p == ']') {
				if (--depth == 0)
					return p + 1;
			}
		}
		return NULL;
	}
	while (p < end && *p != ',' && *p != '}' && *p != ']' && *p != ' ' && *p != '\t' &&
	       *p != '\n' && *p != '\r')
		p++;
	return p;
}

static const char *skip_ws(const char *p, const char *end)
{
	while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r'))
		p++;
	return p;
}

bool sub_json_field(const char *json, size_t len, const char *key, const char **val, size_t *vlen)
{
	const char *p = json, *end = json + len;
	size_t kl = strlen(key);
	p = skip_ws(p, end);
	if (p >= end || *p != '{')
		return false;
	p++;
	for (;;) {
		p = skip_ws(p, end);
		if (p >= end || *p != '"')
			return false;
		const char *ks = p + 1;
		const char *ke = skip_value(p, end);
		if (!ke)
			return false;
		/* Keys we look for never need escapes, so a byte comparison of the raw key suffices. */
		int match = (size_t)(ke - 1 - ks) == kl && memcmp(ks, key, kl) == 0;
		p = skip_ws(ke, end);
		if (p >= end || *p != ':')
			return false;
		p = skip_ws(p + 1, end);
		const char *ve = skip_value(p, end);
		if (!ve)
			return false;
		if (match) {
			*val = p;
			*vlen = (size_t)(ve - p);
			return true;
		}
		p = skip_ws(ve, end);
		if (p >= end || *p != ',')
			return false;
		p++;
	}
}

int64_t sub_json_counter(const char *json, size_t len)
{
	const char *v;
	size_t vl;
	if (!sub_json_field(json, len, "n", &v, &vl) || vl == 0 || vl > 18)
		return -1;
	int64_t n = 0;
	for (size_t i = 0; i < vl; i++) {
		if (v[i] < '0' || v[i] > '9')
			return -1;
		n = n * 10 + (v[i] - '0');
	}
	return n;
}
