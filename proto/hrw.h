/* proto/hrw.h — which daemon takes a stream when a feeder names several: rendezvous (highest
 * random weight) hashing of the stream name over the daemons' endpoint strings. The hash is fixed
 * (FNV-1a 64 with the splitmix64 finaliser) and written down in proto/PROTOCOL.md "Several
 * daemons", so third-party feeders pick the same daemon as mocap-feed. Pure: no I/O. */
#ifndef MOCAP_PROTO_HRW_H
#define MOCAP_PROTO_HRW_H

#include <stddef.h>
#include <stdint.h>

#define PROTO_FNV1A64_BASIS 0xcbf29ce484222325ULL /* FNV-1a 64 offset basis */
#define PROTO_FNV1A64_PRIME 0x100000001b3ULL      /* FNV-1a 64 prime */
#define PROTO_HRW_MAX_NODES 64                    /* most endpoints a list may name */

/* FNV-1a 64 of len bytes, continuing from h (PROTO_FNV1A64_BASIS to start). */
uint64_t proto_hrw_fnv1a64(const void *data, size_t len, uint64_t h);

/* The weight of node for key: splitmix64-finalise(FNV-1a 64 of node's bytes, one 0x00 byte,
 * key's bytes). Both NUL-terminated; the terminators are not hashed. */
uint64_t proto_hrw_score(const char *node, const char *key);

/* Index of the node with the highest proto_hrw_score for key (the first of equal ones), or
 * -EINVAL when n is 0 or a node is NULL. */
int proto_hrw_pick(const char *const *nodes, size_t n, const char *key);

/* Split a comma-separated endpoint list in place (commas become NULs) and append its non-empty
 * items to nodes[*n..max-1]. Returns 0, -EINVAL on an empty item ("a,,b", a trailing comma) or
 * -E2BIG when more than max would be held. The items point into list (caller keeps it alive). */
int proto_hrw_split(char *list, const char **nodes, size_t *n, size_t max);

#endif
