/* client/web/web.c — mocap-web: serves the dashboard (client/web/) over HTTP and relays the daemon's
 * topics to browser tabs over WebSocket (libwebsockets, one event-loop thread; the ZeroMQ side
 * runs on its own thread, client/web/web_relay.c). Each tab holds its own topic set; the bridge
 * subscribes the daemon to the union, so spectrum rows are computed only while a tab shows them.
 * Tabs have bounded queues (client/web/web_client.c): a slow tab loses its oldest data, counted.
 */
#include <errno.h>
#include <arpa/inet.h>
#include <getopt.h>
#include <netdb.h>
#include <libwebsockets.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include "client/common/cli.h"
#include "client/common/cli_curve.h"
#include "client/web/web_client.h"
#include "client/web/web_origin.h"
#include "client/web/web_relay.h"
#include "config.h"

#define PROG "mocap-web"
#define MAX_TABS 64
#define MAX_STREAMS 256
#define MAX_TOPICS (MAX_TABS * WEB_MAX_SUBS)

_Static_assert(WEB_MSG_PRE >= LWS_PRE, "web_msg headroom must cover LWS_PRE");

#ifndef MOCAP_WEB_DATADIR
#define MOCAP_WEB_DATADIR "/usr/local/share/mocapd/web"
#endif
#ifndef MOCAP_WEB_SRCDIR
#define MOCAP_WEB_SRCDIR ""
#endif

typedef struct topic_ref {
	char topic[WEB_MAX_TOPIC];
	int refs;
} topic_ref;

typedef struct bridge {
	struct lws_context *ctx;
	web_relay *relay;
	web_client *tabs[MAX_TABS];
	struct lws *wsi[MAX_TABS];
	size_t n_tabs;
	uint64_t next_id;
	topic_ref topics[MAX_TOPICS];  /* what the daemon is subscribed to for the tabs */
	size_t n_topics;
	web_msg *streams[MAX_STREAMS]; /* the latest stream.<s> message per stream */
	size_t n_streams;
	lws_sorted_usec_list_t tick;
	int ticks;
	bool verbose;
	web_origins origins;           /* pages allowed to open the WebSocket */
	unsigned long long refused;    /* upgrades refused for their Origin */
} bridge;

static bridge B;

static int find_tab(const struct lws *wsi)
{
	for (size_t i = 0; i < B.n_tabs; i++)
		if (B.wsi[i] == wsi)
			return (int)i;
	return -1;
}

static void tab_send(size_t i, web_msg *m)
{
	web_client_push(B.tabs[i], m);
	lws_callback_on_writable(B.wsi[i]);
}

/* A message for one tab only: {"type":"error",...}, hello, pong, bridge stats. */
static void tab_text(size_t i, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void tab_text(size_t i, const char *fmt, ...)
{
	char buf[1024];
	va_list ap;
	va_start(ap, fmt);
	int n = vsnprintf(buf, sizeof(buf), fmt, ap);
	va_end(ap);
	if (n < 0)
		return;
	web_msg *m = web_msg_text(B.tabs[i]->id, buf, (size_t)n < sizeof(buf) ? (size_t)n : sizeof(buf) - 1);
	if (m) {
		tab_send(i, m);
		web_msg_unref(&m);
	}
}

/* JSON-escape err (already one printable line) into out. */
static void json_escape(const char *s, char *out, size_t len)
{
	size_t k = 0;
	for (; *s && k + 3 < len; s++) {
		if (*s == '"' || *s == '\\')
			out[k++] = '\\';
		out[k++] = *s;
	}
	out[k] = 0;
}

static void tab_error(size_t i, const char *err)
{
	char e[600];
	json_escape(err, e, sizeof(e));
	B.tabs[i]->rejected++;
	tab_text(i, "{\"type\":\"error\",\"error\":\"%s\"}", e);
}

static void topic_use(const char *topic, bool on)
{
	for (size_t k = 0; k < B.n_topics; k++) {
		if (strcmp(B.topics[k].topic, topic) != 0)
			continue;
		B.topics[k].refs += on ? 1 : -1;
		if (B.topics[k].refs == 0) {
			web_relay_subscribe(B.relay, topic, false);
			B.topics[k] = B.topics[--B.n_topics];
		}
		return;
	}
	if (on && B.n_topics < MAX_TOPICS) {
		snprintf(B.topics[B.n_topics].topic, WEB_MAX_TOPIC, "%s", topic);
		B.topics[B.n_topics++].refs = 1;
		web_relay_subscribe(B.relay, topic, true);
	}
}

static bool has_sub(const web_sub *subs, size_t n, const char *topic)
{
	for (size_t k = 0; k < n; k++)
		if (strcmp(subs[k].topic, topic) == 0)
			return true;
	return false;
}

/* Replace tab i's topic set; send it the cached stream messages it now wants. */
static void tab_subscribe(size_t i, const web_req *r)
{
	web_client *c = B.tabs[i];
	size_t n_new = 0;
	web_sub fresh[WEB_MAX_SUBS];
	for (size_t k = 0; k < r->n_subs; k++)   /* drop duplicates */
		if (!has_sub(fresh, n_new, r->subs[k].topic))
			fresh[n_new++] = r->subs[k];
	for (size_t k = 0; k < n_new; k++)
		if (!has_sub(c->subs, c->n_subs, fresh[k].topic))
			topic_use(fresh[k].topic, true);
	for (size_t k = 0; k < c->n_subs; k++)
		if (!has_sub(fresh, n_new, c->subs[k].topic))
			topic_use(c->subs[k].topic, false);
	memcpy(c->subs, fresh, n_new * sizeof(fresh[0]));
	c->n_subs = n_new;
	for (size_t s = 0; s < B.n_streams; s++)
		if (web_client_wants(c, B.streams[s]->topic))
			tab_send(i, B.streams[s]);
	tab_text(i, "{\"type\":\"subscribed\",\"topics\":%zu}", n_new);
}

static void tab_request(size_t i)
{
	web_client *c = B.tabs[i];
	web_req r;
	char err[400];
	if (web_req_parse(c->rx, c->rx_len, &r, err, sizeof(err)) < 0) {
		tab_error(i, err);
	} else if (r.kind == WEB_REQ_SUB) {
		tab_subscribe(i, &r);
	} else if (r.kind == WEB_REQ_PING) {
		tab_text(i, "{\"type\":\"pong\",\"id\":%lld}", r.id);
	} else if (web_relay_control(B.relay, c->id, r.id, r.ctl) < 0) {
		tab_error(i, "out of memory");
	}
	free(r.ctl);
	c->rx_len = 0;
}

/* Remember stream.<s>; forget it when its stream ends. */
static void cache_update(web_msg *m)
{
	const char *t = m->topic;
	bool is_stream = strncmp(t, "stream.", 7) == 0;
	bool ended = strncmp(t, "event.", 6) == 0 &&
		     strstr((const char *)m->buf + WEB_MSG_PRE, "\"kind\":\"end\"") != NULL;
	if (!is_stream && !ended)
		return;
	const char *name = t + (is_stream ? 7 : 6);
	for (size_t s = 0; s < B.n_streams; s++) {
		if (strcmp(B.streams[s]->topic + 7, name) != 0)
			continue;
		web_msg_unref(&B.streams[s]);
		B.streams[s] = B.streams[--B.n_streams];
		break;
	}
	if (is_stream && B.n_streams < MAX_STREAMS) {
		web_msg_ref(m);
		B.streams[B.n_streams++] = m;
	}
}

static void drain_relay(void)
{
	web_msg *m;
	while ((m = web_relay_take(B.relay)) != NULL) {
		if (m->dest) {
			for (size_t i = 0; i < B.n_tabs; i++)
				if (B.tabs[i]->id == m->dest)
					tab_send(i, m);
		} else {
			cache_update(m);
			for (size_t i = 0; i < B.n_tabs; i++)
				if (web_client_wants(B.tabs[i], m->topic))
					tab_send(i, m);
		}
		web_msg_unref(&m);
	}
}

static void on_tick(lws_sorted_usec_list_t *sul)
{
	if (cli_stop) {
		lws_cancel_service(B.ctx);
		return;
	}
	if (++B.ticks % 5 == 0) {
		web_relay_stats st;
		web_relay_stats_get(B.relay, &st);
		unsigned long long all = 0;
		for (size_t i = 0; i < B.n_tabs; i++)
			all += B.tabs[i]->dropped;
		for (size_t i = 0; i < B.n_tabs; i++) {
			web_client *c = B.tabs[i];
			tab_text(i,
				 "{\"type\":\"bridge\",\"tab\":%llu,\"tabs\":%zu,\"sent\":%llu,"
				 "\"dropped\":%llu,\"queued\":%zu,\"rejected\":%llu,\"relayed\":%llu,"
				 "\"relay_dropped\":%llu,\"ctl_timeouts\":%llu,\"daemon_topics\":%zu,"
				 "\"dropped_all_tabs\":%llu,\"refused_origins\":%llu,"
				 "\"handshake_failed\":%llu}",
				 (unsigned long long)c->id, B.n_tabs, (unsigned long long)c->sent,
				 (unsigned long long)c->dropped, c->count, (unsigned long long)c->rejected,
				 (unsigned long long)st.received, (unsigned long long)st.dropped,
				 (unsigned long long)st.ctl_timeouts, B.n_topics, all, B.refused,
				 (unsigned long long)st.handshake_failed);
		}
	}
	lws_sul_schedule(B.ctx, 0, &B.tick, on_tick, 200 * LWS_US_PER_MS);
}

static void tab_close(struct lws *wsi)
{
	int i = find_tab(wsi);
	if (i < 0)
		return;
	web_client *c = B.tabs[i];
	for (size_t k = 0; k < c->n_subs; k++)
		topic_use(c->subs[k].topic, false);
	if (B.verbose)
		fprintf(stderr, PROG ": tab %llu closed (sent %llu, dropped %llu)\n",
			(unsigned long long)c->id, (unsigned long long)c->sent,
			(unsigned long long)c->dropped);
	web_client_destroy(&B.tabs[i]);
	B.n_tabs--;
	B.tabs[i] = B.tabs[B.n_tabs];
	B.wsi[i] = B.wsi[B.n_tabs];
}

/* Before the upgrade: refuse a page whose Origin is not in the allow-list (non-zero closes the
 * connection without the 101 answer). The first refusals are logged, all are counted. */
static int origin_check(struct lws *wsi)
{
	char origin[WEB_ORIGIN_HOST + 32];
	int n = lws_hdr_total_length(wsi, WSI_TOKEN_ORIGIN);
	if (n <= 0)
		return web_origins_allows(&B.origins, NULL) ? 0 : -1;
	if ((size_t)n >= sizeof(origin) ||
	    lws_hdr_copy(wsi, origin, (int)sizeof(origin), WSI_TOKEN_ORIGIN) < 0)
		snprintf(origin, sizeof(origin), "(%d bytes)", n);
	else if (web_origins_allows(&B.origins, origin))
		return 0;
	B.refused++;
	if (B.refused <= 20) {
		for (char *c = origin; *c; c++)
			if ((unsigned char)*c < 0x20 || *c == 0x7f)
				*c = '?';
		fprintf(stderr, PROG ": refused a WebSocket from origin '%s' (not this dashboard's; "
			"see --allow-origin)%s\n", origin,
			B.refused == 20 ? "; further refusals are only counted" : "");
	}
	return -1;
}

static int cb_mocap(struct lws *wsi, enum lws_callback_reasons reason, void *user, void *in,
		    size_t len)
{
	int i;
	switch (reason) {
	case LWS_CALLBACK_FILTER_PROTOCOL_CONNECTION:
		return origin_check(wsi);
	case LWS_CALLBACK_ESTABLISHED:
		if (B.n_tabs == MAX_TABS) {
			static const char why[] = "too many tabs";
			lws_close_reason(wsi, LWS_CLOSE_STATUS_POLICY_VIOLATION,
					 (unsigned char *)(uintptr_t)why, sizeof(why) - 1);
			return -1;
		}
		B.tabs[B.n_tabs] = web_client_create(++B.next_id);
		if (!B.tabs[B.n_tabs])
			return -1;
		B.wsi[B.n_tabs] = wsi;
		B.n_tabs++;
		tab_text(B.n_tabs - 1,
			 "{\"type\":\"hello\",\"tab\":%llu,\"version\":\"%s\",\"max_topics\":%d,"
			 "\"max_request\":%d,\"queue\":%d}",
			 (unsigned long long)B.next_id, MOCAPD_VERSION, WEB_MAX_SUBS, WEB_MAX_REQUEST,
			 WEB_QUEUE_MSGS);
		break;
	case LWS_CALLBACK_RECEIVE: {
		i = find_tab(wsi);
		if (i < 0)
			return -1;
		bool final = lws_is_final_fragment(wsi) && lws_remaining_packet_payload(wsi) == 0;
		int rc = web_client_rx(B.tabs[i], in, len, final);
		if (final && lws_frame_is_binary(wsi)) {
			B.tabs[i]->rx_len = 0;
			tab_error(i, "binary frames are not accepted: send JSON text");
		} else if (rc == -EMSGSIZE) {
			char e[100];
			snprintf(e, sizeof(e), "message too large: at most %d bytes", WEB_MAX_REQUEST);
			tab_error(i, e);
		} else if (rc == 1) {
			tab_request((size_t)i);
		}
		break;
	}
	case LWS_CALLBACK_SERVER_WRITEABLE: {
		i = find_tab(wsi);
		if (i < 0)
			break;
		web_msg *m = web_client_pop(B.tabs[i]);
		if (!m)
			break;
		int n = lws_write(wsi, m->buf + WEB_MSG_PRE, m->len, LWS_WRITE_TEXT);
		web_msg_unref(&m);
		if (n < 0)
			return -1;
		B.tabs[i]->sent++;
		if (B.tabs[i]->count)
			lws_callback_on_writable(wsi);
		break;
	}
	case LWS_CALLBACK_CLOSED:
		tab_close(wsi);
		break;
	case LWS_CALLBACK_EVENT_WAIT_CANCELLED:
		drain_relay();
		break;
	default:
		break;
	}
	(void)user;
	return 0;
}

static const struct lws_protocols protocols[] = {
	{ .name = "http", .callback = lws_callback_http_dummy },
	{ .name = "mocap", .callback = cb_mocap, .rx_buffer_size = 16384 },
	{ .name = NULL }
};

static void usage(FILE *f)
{
	fprintf(f,
		"Usage: " PROG " [--endpoint EP] [--control EP] [--listen ADDR:PORT] [--web-root DIR]\n"
		"                 [--allow-origin ORIGIN]...\n"
		"\n"
		"Serve the live dashboard and relay mocapd's topics to the browser over WebSocket.\n"
		"\n"
		"  -e, --endpoint EP   mocapd publish endpoint (default tcp://127.0.0.1:5571)\n"
		"  -c, --control EP    mocapd control endpoint (default tcp://127.0.0.1:5572)\n"
		"  -l, --listen A:P    HTTP address (default 127.0.0.1:8080; port 0 picks a free one)\n"
		"  -w, --web-root DIR  the dashboard's files (default %s,\n"
		"                      or the source tree's client/web when run from the build dir)\n"
		"  -o, --allow-origin ORIGIN\n"
		"                      also accept WebSocket connections from pages of ORIGIN\n"
		"                      (scheme://host[:port]; repeatable; '*' = any page: unsafe).\n"
		"                      By default only this dashboard's own origin is accepted\n"
		"  -v, --verbose       log tabs opening and closing\n"
		CLI_CURVE_HELP
		"  -h, --help          this help;  -V, --version  the version\n"
		"\n"
		"Prints 'mocap-web: listening on http://ADDR:PORT/' when ready.\n"
		"Exit status: 0 ok, 1 runtime error, 2 usage error.\n",
		MOCAP_WEB_DATADIR);
}

static int usage_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int usage_error(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	fprintf(stderr, PROG ": ");
	vfprintf(stderr, fmt, ap);
	fprintf(stderr, " (try --help)\n");
	va_end(ap);
	return 2;
}

static bool has_index(const char *dir)
{
	char p[4200];
	struct stat st;
	snprintf(p, sizeof(p), "%s/index.html", dir);
	return stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

static void wake(void *ud)
{
	lws_cancel_service((struct lws_context *)ud);
}

int main(int argc, char **argv)
{
	const char *ep = "tcp://127.0.0.1:5571", *ctl = "tcp://127.0.0.1:5572";
	const char *listen = "127.0.0.1:8080", *root = NULL;
	static const struct option lo[] = {
		{ "endpoint", required_argument, 0, 'e' },
		{ "control", required_argument, 0, 'c' },
		{ "listen", required_argument, 0, 'l' },
		{ "web-root", required_argument, 0, 'w' },
		{ "allow-origin", required_argument, 0, 'o' },
		{ "verbose", no_argument, 0, 'v' },
		CLI_CURVE_OPTIONS,
		{ "help", no_argument, 0, 'h' },
		{ "version", no_argument, 0, 'V' },
		{ 0, 0, 0, 0 },
	};
	int c;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":e:c:l:w:o:vhV", lo, NULL)) != -1) {
		switch (c) {
		case 'e': ep = optarg; break;
		case 'c': ctl = optarg; break;
		case 'l': listen = optarg; break;
		case 'w': root = optarg; break;
		case 'o': {
			int rc = web_origins_add(&B.origins, optarg);
			if (rc == -ENOSPC)
				return usage_error("--allow-origin: at most %d origins", WEB_MAX_ORIGINS);
			if (rc < 0)
				return usage_error("--allow-origin: '%s' is not an origin "
						   "(expected scheme://host[:port], like "
						   "http://lab-pc:8080, or '*')", optarg);
			break;
		}
		case 'v': B.verbose = true; break;
		case CLI_OPT_SERVER_KEY:
		case CLI_OPT_KEY: cli_curve_option(c, optarg); break;
		case 'h': usage(stdout); return 0;
		case 'V': printf(PROG " " MOCAPD_VERSION "\n"); return 0;
		case ':': return usage_error("option '%s' needs a value", argv[optind - 1]);
		default: return usage_error("unknown option '%s'", argv[optind - 1]);
		}
	}
	int key_rc = cli_curve_load(PROG);
	if (key_rc)
		return key_rc;
	if (optind < argc)
		return usage_error("unexpected argument '%s'", argv[optind]);
	char host[256];
	const char *colon = strrchr(listen, ':');
	char *end;
	long port = colon ? strtol(colon + 1, &end, 10) : -1;
	if (!colon || colon == listen || (size_t)(colon - listen) >= sizeof(host) || !colon[1] ||
	    *end || port < 0 || port > 65535)
		return usage_error("--listen: expected ADDR:PORT (like 127.0.0.1:8080), got '%s'",
				   listen);
	memcpy(host, listen, (size_t)(colon - listen));
	host[colon - listen] = 0;
	/* lws binds to a numeric address (or an interface name): resolve names like localhost */
	char iface[INET_ADDRSTRLEN];
	struct addrinfo hints = { .ai_family = AF_INET, .ai_socktype = SOCK_STREAM }, *ai = NULL;
	int gai = getaddrinfo(host, NULL, &hints, &ai);
	if (gai != 0 || !ai) {
		fprintf(stderr, PROG ": --listen: cannot resolve '%s': %s\n", host, gai_strerror(gai));
		return 1;
	}
	inet_ntop(AF_INET, &((struct sockaddr_in *)(void *)ai->ai_addr)->sin_addr, iface, sizeof(iface));
	/* lws reports a failed bind only in its log: try the address first */
	int probe = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0), one = 1;
	struct sockaddr_in sin = *(struct sockaddr_in *)(void *)ai->ai_addr;
	sin.sin_port = htons((uint16_t)port);
	setsockopt(probe, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
	if (probe < 0 || bind(probe, (struct sockaddr *)&sin, sizeof(sin)) < 0) {
		fprintf(stderr, PROG ": --listen: cannot listen on %s: %s\n", listen, strerror(errno));
		if (probe >= 0)
			close(probe);
		freeaddrinfo(ai);
		return 1;
	}
	close(probe);
	freeaddrinfo(ai);
	if (!root)
		root = has_index(MOCAP_WEB_DATADIR) || !MOCAP_WEB_SRCDIR[0] ? MOCAP_WEB_DATADIR
									   : MOCAP_WEB_SRCDIR;
	if (!has_index(root)) {
		fprintf(stderr, PROG ": --web-root: no index.html in '%s'\n", root);
		return 1;
	}

	signal(SIGPIPE, SIG_IGN);
	cli_stop_on_signals();
	lws_set_log_level(0, NULL);   /* our own one-line errors instead */

	static struct lws_http_mount mount = {
		.mountpoint = "/",
		.def = "index.html",
		.origin_protocol = LWSMPRO_FILE,
		.mountpoint_len = 1,
	};
	mount.origin = root;
	struct lws_context_creation_info info;
	memset(&info, 0, sizeof(info));
	info.port = (int)port;
	info.iface = iface;
	info.protocols = protocols;
	info.mounts = &mount;
	info.options = LWS_SERVER_OPTION_DISABLE_IPV6;
	B.ctx = lws_create_context(&info);
	if (!B.ctx) {
		fprintf(stderr, PROG ": --listen: cannot listen on %s\n", listen);
		return 1;
	}
	char err[512] = "";
	B.relay = web_relay_create(ep, ctl, wake, B.ctx, err, sizeof(err));
	if (!B.relay) {
		fprintf(stderr, PROG ": %s\n", err);
		lws_context_destroy(B.ctx);
		return 1;
	}
	struct lws_vhost *vh = lws_get_vhost_by_name(B.ctx, "default");
	int real_port = vh ? lws_get_vhost_listen_port(vh) : -1;
	if (real_port <= 0) {
		fprintf(stderr, PROG ": --listen: cannot listen on %s (address in use or not on this host)\n",
			listen);
		web_relay_destroy(&B.relay);
		lws_context_destroy(B.ctx);
		return 1;
	}
	char me[256] = "";
	if (strcmp(iface, "0.0.0.0") == 0 && gethostname(me, sizeof(me) - 1) == 0 && me[0] &&
	    web_origins_add_self(&B.origins, me, real_port) < 0)
		me[0] = '\0';
	if (web_origins_add_self(&B.origins, host, real_port) < 0) {
		fprintf(stderr, PROG ": --allow-origin: at most %d origins\n", WEB_MAX_ORIGINS);
		web_relay_destroy(&B.relay);
		lws_context_destroy(B.ctx);
		return 1;
	}
	printf(PROG ": listening on http://%s:%d/ (web root %s)\n", host, real_port, root);
	fflush(stdout);
	lws_sul_schedule(B.ctx, 0, &B.tick, on_tick, 200 * LWS_US_PER_MS);
	while (!cli_stop)
		if (lws_service(B.ctx, 0) < 0)
			break;
	lws_sul_cancel(&B.tick);
	lws_context_destroy(B.ctx);   /* closes the tabs (tab_close frees them) */
	while (B.n_tabs) {
		web_client_destroy(&B.tabs[B.n_tabs - 1]);
		B.n_tabs--;
	}
	web_relay_destroy(&B.relay);
	for (size_t s = 0; s < B.n_streams; s++)
		web_msg_unref(&B.streams[s]);
	return 0;
}
