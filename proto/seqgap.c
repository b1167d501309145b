/* proto/seqgap.c — see seqgap.h. A linear table: a subscriber follows a handful of topics. */
#include "proto/seqgap.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

typedef struct sg_topic {
	char *name;
	size_t len;
	uint64_t last;
} sg_topic;

struct proto_seqgap {
	sg_topic *t;
	size_t n, max;
};

proto_seqgap *proto_seqgap_create(size_t max_topics)
{
	proto_seqgap *g = calloc(1, sizeof(*g));
	if (!g)
		return NULL;
	g->max = max_topics;
	g->t = calloc(max_topics ? max_topics : 1, sizeof(*g->t));
	if (!g->t) {
		free(g);
		return NULL;
	}
	return g;
}

void proto_seqgap_destroy(proto_seqgap **g)
{
	if (!g || !*g)
		return;
	for (size_t i = 0; i < (*g)->n; i++)
		free((*g)->t[i].name);
	free((*g)->t);
	free(*g);
	*g = NULL;
}

int64_t proto_seqgap_note(proto_seqgap *g, const char *topic, size_t tlen, uint64_t seq,
			  uint64_t *first, uint64_t *last)
{
	size_t i = 0;
	while (i < g->n && !(g->t[i].len == tlen && memcmp(g->t[i].name, topic, tlen) == 0))
		i++;
	if (i == g->n) {
		if (g->n == g->max)
			return 0;
		char *c = malloc(tlen + 1);
		if (!c)
			return -ENOMEM;
		memcpy(c, topic, tlen);
		c[tlen] = 0;
		g->t[i] = (sg_topic){ c, tlen, seq };
		g->n++;
		return 0;
	}
	uint64_t prev = g->t[i].last;
	g->t[i].last = seq;
	if (seq <= prev + 1)
		return 0; /* in order, or back: a new baseline */
	*first = prev + 1;
	*last = seq - 1;
	return (int64_t)(seq - prev - 1);
}

int64_t proto_seqgap_seq_of(const char *json, size_t len)
{
	const char *end = json + len, *p = json;
	int depth = 0;
	while (p < end) {
		char c = *p;
		if (c == '"') {
			const char *s = ++p;
			while (p < end && *p != '"')
				p += (*p == '\\' && p + 1 < end) ? 2 : 1;
			if (p >= end)
				return -1;
			size_t k = (size_t)(p - s);
			p++;
			if (depth == 1 && k == 3 && memcmp(s, "seq", 3) == 0 && p < end && *p == ':') {
				p++;
				int64_t v = 0;
				if (p >= end || *p < '0' || *p > '9')
					return -1;
				for (; p < end && *p >= '0' && *p <= '9'; p++) {
					if (v > (INT64_MAX - 9) / 10)
						return -1;
					v = v * 10 + (*p - '0');
				}
				return v;
			}
			continue;
		}
		if (c == '{' || c == '[')
			depth++;
		else if (c == '}' || c == ']')
			depth--;
		p++;
	}
	return -1;
}
