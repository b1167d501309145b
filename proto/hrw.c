/* proto/hrw.c — rendezvous hashing of stream names over daemon endpoints (proto/hrw.h). FNV-1a 64
 * alone mixes the last bytes weakly into the high bits, so its result goes through the splitmix64
 * finaliser (Steele, Lea, Flood 2014) before weights are compared. Both are fixed for good: a
 * change would move streams between daemons for every feeder that follows PROTOCOL.md. */
#include <errno.h>
#include <string.h>

#include "proto/hrw.h"

uint64_t proto_hrw_fnv1a64(const void *data, size_t len, uint64_t h)
{
	const unsigned char *p = data;
	for (size_t i = 0; i < len; i++) {
		h ^= p[i];
		h *= PROTO_FNV1A64_PRIME;
	}
	return h;
}

static uint64_t mix64(uint64_t z)
{
	z ^= z >> 30;
	z *= 0xbf58476d1ce4e5b9ULL;
	z ^= z >> 27;
	z *= 0x94d049bb133111ebULL;
	z ^= z >> 31;
	return z;
}

uint64_t proto_hrw_score(const char *node, const char *key)
{
	static const unsigned char zero = 0;
	uint64_t h = proto_hrw_fnv1a64(node, strlen(node), PROTO_FNV1A64_BASIS);
	h = proto_hrw_fnv1a64(&zero, 1, h);
	h = proto_hrw_fnv1a64(key, strlen(key), h);
	return mix64(h);
}

int proto_hrw_pick(const char *const *nodes, size_t n, const char *key)
{
	if (n == 0 || n > PROTO_HRW_MAX_NODES || !key)
		return -EINVAL;
	int best = -1;
	uint64_t best_w = 0;
	for (size_t i = 0; i < n; i++) {
		if (!nodes[i])
			return -EINVAL;
		uint64_t w = proto_hrw_score(nodes[i], key);
		if (best < 0 || w > best_w) {
			best = (int)i;
			best_w = w;
		}
	}
	return best;
}

int proto_hrw_split(char *list, const char **nodes, size_t *n, size_t max)
{
	char *p = list;
	for (;;) {
		char *comma = strchr(p, ',');
		if (comma)
			*comma = 0;
		if (!*p)
			return -EINVAL;
		if (*n >= max)
			return -E2BIG;
		nodes[(*n)++] = p;
		if (!comma)
			return 0;
		p = comma + 1;
	}
}
