/* daemon/peers.c — publish-socket connections and their stalls (see peers.h). A connection's
 * descriptor is identified by the inode of its socket as well, checked at every sample, so a
 * descriptor that libzmq closed and the kernel gave to another socket is never taken for it. */
#include "daemon/peers.h"

#include <arpa/inet.h>
#include <errno.h>
#include <linux/sockios.h>
#include <linux/tcp.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <zmq.h>

#include "daemon/log.h"

#define PEERS_MAX 4096   /* connections tracked; more are counted as untracked */
#define PEERS_LISTED 32  /* stalled peers listed in a stats message */

typedef struct peer {
	int fd;
	int tcp;
	ino_t ino;
	char name[80];         /* "127.0.0.1:40312", "[::1]:40312" or "ipc pid 1234" */
	double since;          /* connected (monotonic s) */
	int sampled;           /* outq/acked hold a sample */
	uint64_t outq, acked;  /* the last sample */
	int stalled;           /* over the last interval */
	int counted;           /* the last interval's messages are in missed_max */
	uint64_t last_pub;     /* messages published over the last interval */
	uint64_t stalls;       /* stall episodes */
	double stalled_s;
	uint64_t missed_max;
} peer;

struct daemon_peers {
	void *pub, *mon;
	int teed;               /* the events come from the ZAP handler; no monitor of our own */
	uint64_t hwm;
	peer *tab;
	size_t n;
	uint64_t untracked;     /* connections not tracked (table full) */
	uint64_t ever_stalled;  /* connections that stalled at least once, closed ones included */
	uint64_t missed_closed; /* missed_max of closed connections */
	uint64_t last_published;
	double last_t;
};

daemon_peers *daemon_peers_create(void *ctx, void *pub, uint64_t hwm, int teed)
{
	daemon_peers *p = calloc(1, sizeof(*p));
	if (!p)
		return NULL;
	p->pub = pub;
	p->hwm = hwm;
	p->teed = teed;
	p->tab = calloc(PEERS_MAX, sizeof(peer));
	if (!p->tab ||
	    (!teed &&
	     zmq_socket_monitor(pub, DAEMON_PEERS_EP, ZMQ_EVENT_ACCEPTED | ZMQ_EVENT_DISCONNECTED) < 0) ||
	    !(p->mon = zmq_socket(ctx, ZMQ_PAIR))) {
		daemon_log(LOG_WARNING, "publish: no connection monitor (%s): no per-subscriber counts",
			   zmq_strerror(zmq_errno()));
		daemon_peers_destroy(&p);
		return NULL;
	}
	int zero = 0, big = 100000; /* events queued between stats ticks */
	zmq_setsockopt(p->mon, ZMQ_LINGER, &zero, sizeof(zero));
	zmq_setsockopt(p->mon, ZMQ_RCVHWM, &big, sizeof(big));
	if (zmq_connect(p->mon, DAEMON_PEERS_EP) < 0) {
		daemon_log(LOG_WARNING, "publish: connection monitor: %s", zmq_strerror(zmq_errno()));
		daemon_peers_destroy(&p);
		return NULL;
	}
	return p;
}

void daemon_peers_destroy(daemon_peers **pp)
{
	if (!pp || !*pp)
		return;
	daemon_peers *p = *pp;
	if (p->mon) {
		if (!p->teed)
			zmq_socket_monitor(p->pub, NULL, 0);
		zmq_close(p->mon);
	}
	free(p->tab);
	free(p);
	*pp = NULL;
}

static void peer_name(peer *e)
{
	struct sockaddr_storage ss;
	socklen_t sl = sizeof(ss);
	char ip[INET6_ADDRSTRLEN] = "?";
	snprintf(e->name, sizeof(e->name), "fd %d", e->fd);
	if (getpeername(e->fd, (struct sockaddr *)&ss, &sl) < 0)
		return;
	if (ss.ss_family == AF_INET) {
		struct sockaddr_in *a = (struct sockaddr_in *)&ss;
		inet_ntop(AF_INET, &a->sin_addr, ip, sizeof(ip));
		snprintf(e->name, sizeof(e->name), "%s:%u", ip, ntohs(a->sin_port));
		e->tcp = 1;
	} else if (ss.ss_family == AF_INET6) {
		struct sockaddr_in6 *a = (struct sockaddr_in6 *)&ss;
		inet_ntop(AF_INET6, &a->sin6_addr, ip, sizeof(ip));
		snprintf(e->name, sizeof(e->name), "[%s]:%u", ip, ntohs(a->sin6_port));
		e->tcp = 1;
	} else if (ss.ss_family == AF_UNIX) {
		struct ucred cr;
		socklen_t cl = sizeof(cr);
		if (getsockopt(e->fd, SOL_SOCKET, SO_PEERCRED, &cr, &cl) == 0)
			snprintf(e->name, sizeof(e->name), "ipc pid %ld", (long)cr.pid);
	}
}

static void drop_at(daemon_peers *p, size_t i)
{
	p->missed_closed += p->tab[i].missed_max;
	p->tab[i] = p->tab[--p->n];
}

static void forget_fd(daemon_peers *p, int fd)
{
	for (size_t i = 0; i < p->n; i++)
		if (p->tab[i].fd == fd) {
			drop_at(p, i);
			return;
		}
}

static void accepted(daemon_peers *p, int fd, double now)
{
	struct stat st;
	forget_fd(p, fd); /* a missed close: the descriptor is someone else's now */
	if (fstat(fd, &st) < 0)
		return;
	if (p->n == PEERS_MAX) {
		p->untracked++;
		return;
	}
	peer *e = &p->tab[p->n++];
	memset(e, 0, sizeof(*e));
	e->fd = fd;
	e->ino = st.st_ino;
	e->since = now;
	peer_name(e);
}

static void read_events(daemon_peers *p, double now)
{
	for (;;) {
		zmq_msg_t ev, addr;
		zmq_msg_init(&ev);
		if (zmq_msg_recv(&ev, p->mon, ZMQ_DONTWAIT) < 0) {
			zmq_msg_close(&ev);
			return;
		}
		uint16_t kind = 0;
		uint32_t value = 0;
		if (zmq_msg_size(&ev) >= 6) {
			const unsigned char *d = zmq_msg_data(&ev);
			memcpy(&kind, d, 2);
			memcpy(&value, d + 2, 4);
		}
		int more = zmq_msg_more(&ev);
		zmq_msg_close(&ev);
		while (more) { /* the endpoint frame */
			zmq_msg_init(&addr);
			if (zmq_msg_recv(&addr, p->mon, 0) < 0)
				more = 0;
			else
				more = zmq_msg_more(&addr);
			zmq_msg_close(&addr);
		}
		if (kind == ZMQ_EVENT_ACCEPTED)
			accepted(p, (int)value, now);
		else if (kind == ZMQ_EVENT_DISCONNECTED)
			forget_fd(p, (int)value);
	}
}

/* The kernel's view of one connection: 0, or -1 when its descriptor is no longer it. */
static int sample(peer *e, uint64_t *outq, uint64_t *acked)
{
	struct stat st;
	int q = 0;
	if (fstat(e->fd, &st) < 0 || st.st_ino != e->ino || ioctl(e->fd, SIOCOUTQ, &q) < 0)
		return -1;
	*outq = q > 0 ? (uint64_t)q : 0;
	*acked = 0;
	if (e->tcp) {
		struct tcp_info ti;
		socklen_t tl = sizeof(ti);
		memset(&ti, 0, sizeof(ti));
		if (getsockopt(e->fd, IPPROTO_TCP, TCP_INFO, &ti, &tl) == 0)
			*acked = ti.tcpi_bytes_acked;
	}
	return 0;
}

void daemon_peers_tick(daemon_peers *p, uint64_t published, double now)
{
	if (!p)
		return;
	read_events(p, now);
	uint64_t pub = published - p->last_published;
	double dt = p->last_t > 0 ? now - p->last_t : 0;
	p->last_published = published;
	p->last_t = now;
	for (size_t i = p->n; i-- > 0;) {
		peer *e = &p->tab[i];
		uint64_t q, a;
		if (sample(e, &q, &a) < 0) {
			drop_at(p, i);
			continue;
		}
		if (!e->sampled) {
			e->sampled = 1;
		} else {
			int stalled = q > 0 && q == e->outq && a == e->acked;
			if (stalled) {
				if (!e->stalled) {
					/* it stopped moving during the interval before: from its start */
					e->stalls++;
					if (e->stalls == 1)
						p->ever_stalled++;
					if (!e->counted)
						e->missed_max += e->last_pub;
				}
				e->stalled_s += dt;
				e->missed_max += pub;
			} else if (e->stalled) {
				e->missed_max += pub; /* moving again: its queue was full at the start */
			}
			e->counted = stalled || e->stalled;
			e->stalled = stalled;
		}
		e->outq = q;
		e->acked = a;
		e->last_pub = pub;
	}
}

int daemon_peers_json(const daemon_peers *p, proto_jsonw *w, double now)
{
	proto_jsonw_key(w, "subscribers");
	proto_jsonw_obj_begin(w);
	size_t stalled = 0;
	uint64_t missed = p->missed_closed;
	for (size_t i = 0; i < p->n; i++) {
		stalled += p->tab[i].stalled != 0;
		missed += p->tab[i].missed_max;
	}
	proto_jsonw_kv_u64(w, "connected", p->n + p->untracked);
	proto_jsonw_kv_u64(w, "untracked", p->untracked);
	proto_jsonw_kv_u64(w, "stalled", stalled);
	proto_jsonw_kv_u64(w, "ever_stalled", p->ever_stalled);
	proto_jsonw_kv_u64(w, "missed_max", missed);
	proto_jsonw_kv_u64(w, "hwm", p->hwm);
	proto_jsonw_key(w, "peers");
	proto_jsonw_arr_begin(w);
	size_t listed = 0;
	for (size_t i = 0; i < p->n && listed < PEERS_LISTED; i++) {
		const peer *e = &p->tab[i];
		if (!e->stalls)
			continue;
		listed++;
		proto_jsonw_obj_begin(w);
		proto_jsonw_kv_str(w, "peer", e->name);
		proto_jsonw_kv_double(w, "connected_s", now - e->since);
		proto_jsonw_kv_bool(w, "stalled", e->stalled != 0);
		proto_jsonw_kv_u64(w, "stalls", e->stalls);
		proto_jsonw_kv_double(w, "stalled_s", e->stalled_s);
		proto_jsonw_kv_u64(w, "queued_bytes", e->outq);
		proto_jsonw_kv_u64(w, "missed_max", e->missed_max);
		proto_jsonw_obj_end(w);
	}
	proto_jsonw_arr_end(w);
	return proto_jsonw_obj_end(w);
}
