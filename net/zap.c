/* net/zap.c — the ZAP handler thread and refusal log (see zap.h), shared by mocapd and mocap-hub;
 * every line goes through the caller's net_log_fn. One thread polls the ZAP REP
 * socket, one PAIR per watched socket's monitor, and a quit PAIR. A ZAP request (RFC 27: version,
 * request id, domain, address, identity, mechanism, credentials) is answered 200 with the role as
 * user id and the key's first 8 Z85 characters as the "X-Key" property, or 400. Monitors give
 * handshake failures without the peer; the peer's address is taken when its connection is
 * accepted (getpeername, or SO_PEERCRED on ipc) and matched by file descriptor at the
 * disconnection that follows the failure; a connection closed before that is read counts as
 * peer "?" (logged once per reason and socket, like any other peer). libzmq keeps one monitor
 * per socket, so a watch can pass its socket's ACCEPTED and DISCONNECTED events on to a second
 * reader (the "tee", a PAIR this handler binds). Before the watched sockets close, net_zap_unwatch
 * stops their monitors: libzmq 4.3 drops, without freeing it, an event it cannot deliver (for
 * instance once our reading PAIR is gone), so no monitor may outlive its reader.
 */
#include "net/zap.h"

#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <zmq.h>

#include <syslog.h>

#define ZAP_LOGGED_MAX 1024 /* distinct (reason, peer, key) logged; later ones only counted */
#define ZAP_FDS 64          /* accepted connections remembered per watched socket */
#define ZAP_PEER_MAX 64

typedef struct zap_watch {
	void *sock;                  /* the watched socket (the caller's; only unwatch touches it) */
	void *mon;                   /* PAIR connected to the socket's monitor */
	void *tee;                   /* NULL, or a bound PAIR the connection events are passed to */
	char domain[16];
	int pending;                 /* a handshake failure waits for its disconnection: reason + 1 */
	struct {
		int fd;
		char peer[ZAP_PEER_MAX];
	} fds[ZAP_FDS];
	size_t next_fd;
} zap_watch;

struct net_zap {
	void *ctx;                   /* borrowed */
	void *rep;                   /* bound inproc://zeromq.zap.01; the thread's once started */
	void *quit_rx, *quit_tx;     /* thread side, main side */
	zap_watch watch[ZAP_WATCH_MAX];
	size_t n_watch;
	proto_keys keys;             /* owned; replaced by net_zap_set_keys (SIGHUP) */
	pthread_mutex_t keys_lock;   /* guards keys: the handler thread reads, the main one swaps */
	net_log_fn log;              /* the caller's logger */
	pthread_t thread;
	int started;
	atomic_uint_least64_t count[ZAP_REASONS];
	pthread_mutex_t lock;        /* guards logged / n_logged */
	char (*logged)[ZAP_PEER_MAX * 2 + 32];
	size_t n_logged;
	int told_full;
};

static const char *const reason_names[ZAP_REASONS] = { "unknown_key", "wrong_role", "not_curve",
						       "bad_handshake", "request_role" };

const char *net_zap_reason_name(zap_reason r)
{
	return r < ZAP_REASONS ? reason_names[r] : "?";
}

/* Keep a peer-supplied string printable and short. */
static void clean(char *out, size_t cap, const char *s, size_t n)
{
	size_t k = 0;
	for (size_t i = 0; i < n && k + 1 < cap; i++)
		out[k++] = (s[i] > 0x20 && s[i] < 0x7f) ? s[i] : '?';
	out[k] = 0;
}

void net_zap_refuse(net_zap *z, zap_reason r, const char *domain, const char *peer,
		       const char *key, const char *detail)
{
	if (!z || r >= ZAP_REASONS)
		return;
	atomic_fetch_add(&z->count[r], 1);
	char id[sizeof(*z->logged)];
	snprintf(id, sizeof(id), "%s|%s|%s|%s", reason_names[r], domain, peer, key);
	pthread_mutex_lock(&z->lock);
	size_t i = 0;
	while (i < z->n_logged && strcmp(z->logged[i], id) != 0)
		i++;
	int fresh = i == z->n_logged && z->n_logged < ZAP_LOGGED_MAX;
	if (fresh)
		memcpy(z->logged[z->n_logged++], id, sizeof(id));
	int full = !fresh && i == z->n_logged && !z->told_full;
	if (full)
		z->told_full = 1;
	pthread_mutex_unlock(&z->lock);
	if (fresh)
		z->log(LOG_WARNING, "security: refused %s peer %s key %s: %s (%s)", domain,
			   peer[0] ? peer : "?", key[0] ? key : "-", detail, reason_names[r]);
	else if (full)
		z->log(LOG_WARNING, "security: more than %d refused peers; further refusals are "
			   "counted in stats but not logged", ZAP_LOGGED_MAX);
}

void net_zap_counts(net_zap *z, uint64_t out[ZAP_REASONS])
{
	for (int r = 0; r < ZAP_REASONS; r++)
		out[r] = z ? atomic_load(&z->count[r]) : 0;
}

/* ---- ZAP requests ---- */

static int role_admits(const char *domain, proto_role role)
{
	if (role == PROTO_ROLE_ADMIN)
		return 1;
	if (strcmp(domain, "ingest") == 0)
		return role == PROTO_ROLE_FEED;
	if (strcmp(domain, "publish") == 0 || strcmp(domain, "control") == 0)
		return role == PROTO_ROLE_READ;
	return 0;
}

static void send_part(void *s, const void *p, size_t n, int more)
{
	zmq_send(s, p, n, more ? ZMQ_SNDMORE : 0);
}

static void zap_request(net_zap *z)
{
	zmq_msg_t part[8];
	int n = 0, more = 1;
	while (more) {
		zmq_msg_t m;
		zmq_msg_init(&m);
		if (zmq_msg_recv(&m, z->rep, ZMQ_DONTWAIT) < 0) {
			zmq_msg_close(&m);
			break;
		}
		more = zmq_msg_more(&m);
		if (n < 8)
			part[n++] = m;
		else
			zmq_msg_close(&m);
	}
	if (n == 0)
		return;
	/* frames: 0 version, 1 request id, 2 domain, 3 address, 4 identity, 5 mechanism, 6.. creds */
	char domain[16] = "?", peer[ZAP_PEER_MAX] = "", mech[16] = "", key8[9] = "";
	if (n > 2)
		clean(domain, sizeof(domain), zmq_msg_data(&part[2]), zmq_msg_size(&part[2]));
	if (n > 3)
		clean(peer, sizeof(peer), zmq_msg_data(&part[3]), zmq_msg_size(&part[3]));
	if (n > 5)
		clean(mech, sizeof(mech), zmq_msg_data(&part[5]), zmq_msg_size(&part[5]));
	const char *status = "400", *text = "refused";
	const char *user = "";
	if (n < 7 || strcmp(mech, "CURVE") != 0 || zmq_msg_size(&part[6]) != PROTO_KEY_BYTES) {
		net_zap_refuse(z, ZAP_NOT_CURVE, domain, peer, "", "not a CURVE client");
	} else {
		const uint8_t *k = zmq_msg_data(&part[6]);
		char z85[PROTO_KEY_Z85_LEN + 1];
		proto_key_z85_encode(k, z85);
		memcpy(key8, z85, 8);
		pthread_mutex_lock(&z->keys_lock);
		const proto_key_entry *e = proto_keys_find(&z->keys, k);
		proto_role role = e ? e->role : PROTO_ROLE_NONE;
		pthread_mutex_unlock(&z->keys_lock);
		if (role == PROTO_ROLE_NONE) {
			net_zap_refuse(z, ZAP_UNKNOWN_KEY, domain, peer, key8, "key not in the client list");
		} else if (!role_admits(domain, role)) {
			char d[96];
			snprintf(d, sizeof(d), "role %s may not use the %s socket", proto_role_name(role),
				 domain);
			net_zap_refuse(z, ZAP_WRONG_ROLE, domain, peer, key8, d);
		} else {
			status = "200";
			text = "OK";
			user = proto_role_name(role);
		}
	}
	/* reply: version, request id, status code, status text, user id, metadata */
	send_part(z->rep, "1.0", 3, 1);
	if (n > 1)
		send_part(z->rep, zmq_msg_data(&part[1]), zmq_msg_size(&part[1]), 1);
	else
		send_part(z->rep, "", 0, 1);
	send_part(z->rep, status, 3, 1);
	send_part(z->rep, text, strlen(text), 1);
	send_part(z->rep, user, strlen(user), 1);
	/* metadata (ZMTP property list): "X-Key" = the key's first 8 Z85 characters */
	unsigned char md[1 + 5 + 4 + 8];
	size_t ml = 0;
	if (status[0] == '2') {
		md[0] = 5;
		memcpy(md + 1, "X-Key", 5);
		md[6] = md[7] = md[8] = 0;
		md[9] = 8;
		memcpy(md + 10, key8, 8);
		ml = sizeof(md);
	}
	send_part(z->rep, md, ml, 0);
	for (int i = 0; i < n; i++)
		zmq_msg_close(&part[i]);
}

/* ---- monitors ---- */

static void peer_of_fd(int fd, char *out, size_t cap)
{
	struct sockaddr_storage ss;
	socklen_t sl = sizeof(ss);
	out[0] = 0;
	if (getpeername(fd, (struct sockaddr *)&ss, &sl) < 0)
		return;
	if (ss.ss_family == AF_INET) {
		char a[INET_ADDRSTRLEN];
		struct sockaddr_in *in = (struct sockaddr_in *)&ss;
		if (inet_ntop(AF_INET, &in->sin_addr, a, sizeof(a)))
			snprintf(out, cap, "%s", a); /* no port: a reconnecting client is one peer */
	} else if (ss.ss_family == AF_INET6) {
		char a[INET6_ADDRSTRLEN];
		struct sockaddr_in6 *in6 = (struct sockaddr_in6 *)&ss;
		if (inet_ntop(AF_INET6, &in6->sin6_addr, a, sizeof(a)))
			snprintf(out, cap, "%s", a);
	} else if (ss.ss_family == AF_UNIX) {
		struct ucred uc;
		socklen_t ul = sizeof(uc);
		if (getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &uc, &ul) == 0)
			snprintf(out, cap, "ipc:pid=%ld,uid=%ld", (long)uc.pid, (long)uc.uid);
	}
}

static void monitor_event(net_zap *z, zap_watch *w)
{
	zmq_msg_t a, b;
	zmq_msg_init(&a);
	zmq_msg_init(&b);
	if (zmq_msg_recv(&a, w->mon, ZMQ_DONTWAIT) < 0)
		goto out;
	if (!zmq_msg_more(&a) || zmq_msg_recv(&b, w->mon, 0) < 0 || zmq_msg_size(&a) < 6)
		goto out;
	while (zmq_msg_more(&b)) { /* no further parts in v1 events; drain any */
		zmq_msg_close(&b);
		zmq_msg_init(&b);
		if (zmq_msg_recv(&b, w->mon, 0) < 0)
			break;
	}
	const unsigned char *d = zmq_msg_data(&a);
	uint16_t ev;
	uint32_t val;
	memcpy(&ev, d, 2);
	memcpy(&val, d + 2, 4);
	if (w->tee && (ev == ZMQ_EVENT_ACCEPTED || ev == ZMQ_EVENT_DISCONNECTED))
		zmq_send(w->tee, d, 6, ZMQ_DONTWAIT); /* the event frame alone; a full queue drops it */
	if (ev == ZMQ_EVENT_ACCEPTED) {
		size_t i = w->next_fd++ % ZAP_FDS;
		w->fds[i].fd = (int)val;
		peer_of_fd((int)val, w->fds[i].peer, sizeof(w->fds[i].peer));
	} else if (ev == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL || ev == ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL) {
		w->pending = 1 + (ev == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL &&
						  val == ZMQ_PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH
					  ? ZAP_NOT_CURVE
					  : ZAP_BAD_HANDSHAKE);
	} else if (ev == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH) {
		w->pending = 0; /* refused by zap_request: counted there */
	} else if (ev == ZMQ_EVENT_DISCONNECTED) {
		const char *peer = "";
		for (size_t i = 0; i < ZAP_FDS; i++)
			if (w->fds[i].fd == (int)val && w->fds[i].peer[0]) {
				peer = w->fds[i].peer;
				w->fds[i].fd = -1;
			}
		if (w->pending) {
			zap_reason r = (zap_reason)(w->pending - 1);
			w->pending = 0;
			net_zap_refuse(z, r, w->domain, peer, "",
					  r == ZAP_NOT_CURVE ? "not a CURVE client"
							     : "CURVE handshake failed (wrong server key?)");
		}
	}
out:
	zmq_msg_close(&a);
	zmq_msg_close(&b);
}

static void *zap_main(void *arg)
{
	net_zap *z = arg;
	zmq_pollitem_t items[2 + ZAP_WATCH_MAX];
	size_t n = 0;
	items[n++] = (zmq_pollitem_t){ z->quit_rx, 0, ZMQ_POLLIN, 0 };
	items[n++] = (zmq_pollitem_t){ z->rep, 0, ZMQ_POLLIN, 0 };
	for (size_t i = 0; i < z->n_watch; i++)
		items[n++] = (zmq_pollitem_t){ z->watch[i].mon, 0, ZMQ_POLLIN, 0 };
	for (;;) {
		if (zmq_poll(items, (int)n, -1) < 0) {
			if (zmq_errno() == EINTR)
				continue;
			break; /* ETERM: the context is shutting down */
		}
		if (items[0].revents & ZMQ_POLLIN)
			break;
		if (items[1].revents & ZMQ_POLLIN)
			zap_request(z);
		for (size_t i = 0; i < z->n_watch; i++)
			if (items[2 + i].revents & ZMQ_POLLIN)
				monitor_event(z, &z->watch[i]);
	}
	return NULL;
}

net_zap *net_zap_create(void *ctx, proto_keys *keys, net_log_fn log)
{
	net_zap *z = calloc(1, sizeof(*z));
	if (!z || !(z->logged = calloc(ZAP_LOGGED_MAX, sizeof(*z->logged)))) {
		log(LOG_ERR, "security: out of memory");
		free(z);
		return NULL;
	}
	pthread_mutex_init(&z->lock, NULL);
	pthread_mutex_init(&z->keys_lock, NULL);
	z->log = log;
	z->ctx = ctx;
	z->keys = *keys;
	*keys = (proto_keys){ 0, NULL };
	int zero = 0;
	z->rep = zmq_socket(ctx, ZMQ_REP);
	z->quit_rx = zmq_socket(ctx, ZMQ_PAIR);
	z->quit_tx = zmq_socket(ctx, ZMQ_PAIR);
	if (!z->rep || !z->quit_rx || !z->quit_tx || zmq_bind(z->rep, "inproc://zeromq.zap.01") < 0 ||
	    zmq_bind(z->quit_rx, "inproc://mocapd-zap-quit") < 0 ||
	    zmq_connect(z->quit_tx, "inproc://mocapd-zap-quit") < 0) {
		z->log(LOG_ERR, "security: cannot start the ZAP handler: %s", zmq_strerror(zmq_errno()));
		net_zap_destroy(&z);
		return NULL;
	}
	zmq_setsockopt(z->rep, ZMQ_LINGER, &zero, sizeof(zero));
	zmq_setsockopt(z->quit_tx, ZMQ_LINGER, &zero, sizeof(zero));
	return z;
}

int net_zap_watch(net_zap *z, void *sock, const char *domain, const char *tee)
{
	if (z->n_watch == ZAP_WATCH_MAX || z->started)
		return -1;
	zap_watch *w = &z->watch[z->n_watch];
	char ep[64];
	snprintf(ep, sizeof(ep), "inproc://mocapd-zapmon-%zu", z->n_watch);
	snprintf(w->domain, sizeof(w->domain), "%s", domain);
	for (size_t i = 0; i < ZAP_FDS; i++)
		w->fds[i].fd = -1;
	int events = ZMQ_EVENT_ACCEPTED | ZMQ_EVENT_DISCONNECTED | ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL |
		     ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL | ZMQ_EVENT_HANDSHAKE_FAILED_AUTH;
	int zero = 0, big = 100000; /* the tee's reader takes its events once a stats interval */
	if (tee && (!(w->tee = zmq_socket(z->ctx, ZMQ_PAIR)) ||
		    zmq_setsockopt(w->tee, ZMQ_LINGER, &zero, sizeof(zero)) < 0 ||
		    zmq_setsockopt(w->tee, ZMQ_SNDHWM, &big, sizeof(big)) < 0 || zmq_bind(w->tee, tee) < 0))
		goto fail;
	if (zmq_socket_monitor(sock, ep, events) < 0)
		goto fail;
	w->sock = sock;
	if (!(w->mon = zmq_socket(z->ctx, ZMQ_PAIR)) || zmq_connect(w->mon, ep) < 0)
		goto fail;
	zmq_setsockopt(w->mon, ZMQ_LINGER, &zero, sizeof(zero));
	z->n_watch++;
	return 0;
fail:
	z->log(LOG_ERR, "security: cannot monitor the %s socket: %s", domain, zmq_strerror(zmq_errno()));
	if (w->sock)
		zmq_socket_monitor(w->sock, NULL, 0);
	if (w->mon)
		zmq_close(w->mon);
	if (w->tee)
		zmq_close(w->tee);
	w->sock = w->mon = w->tee = NULL;
	return -1;
}

void net_zap_unwatch(net_zap *z)
{
	if (!z)
		return;
	for (size_t i = 0; i < z->n_watch; i++)
		if (z->watch[i].sock) {
			zmq_socket_monitor(z->watch[i].sock, NULL, 0);
			z->watch[i].sock = NULL;
		}
}

size_t net_zap_set_keys(net_zap *z, proto_keys *keys)
{
	proto_keys old;
	pthread_mutex_lock(&z->keys_lock);
	old = z->keys;
	z->keys = *keys;
	pthread_mutex_unlock(&z->keys_lock);
	*keys = (proto_keys){ 0, NULL };
	size_t n = old.n;
	proto_keys_free(&old);
	return n;
}

int net_zap_start(net_zap *z)
{
	int r = pthread_create(&z->thread, NULL, zap_main, z);
	if (r) {
		z->log(LOG_ERR, "security: cannot start the ZAP thread: %s", strerror(r));
		return -1;
	}
	z->started = 1;
	return 0;
}

void net_zap_destroy(net_zap **zp)
{
	net_zap *z = zp ? *zp : NULL;
	if (!z)
		return;
	if (z->started) {
		zmq_send(z->quit_tx, "q", 1, ZMQ_DONTWAIT);
		pthread_join(z->thread, NULL);
	}
	net_zap_unwatch(z); /* normally done already, before the sockets closed */
	for (size_t i = 0; i < z->n_watch; i++) {
		if (z->watch[i].mon)
			zmq_close(z->watch[i].mon);
		if (z->watch[i].tee)
			zmq_close(z->watch[i].tee);
	}
	if (z->rep)
		zmq_close(z->rep);
	if (z->quit_rx)
		zmq_close(z->quit_rx);
	if (z->quit_tx)
		zmq_close(z->quit_tx);
	pthread_mutex_destroy(&z->lock);
	pthread_mutex_destroy(&z->keys_lock);
	proto_keys_free(&z->keys);
	free(z->logged);
	free(z);
	*zp = NULL;
}
