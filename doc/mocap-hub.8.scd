mocap-hub(8)

# NAME

mocap-hub - one publish and one control endpoint in front of several mocapd

# SYNOPSIS

*mocap-hub* [*--config* _FILE_] [*--daemon* [_NAME_=]_PUBLISH_,_CONTROL_]... [*--publish* _EP_] [*--control* _EP_] [*--check-config*] [*-v*]

# DESCRIPTION

A lab with one *mocapd*(8) per capture PC runs one *mocap-hub* to give dashboards
(*mocap-web*(1)), recorders (*mocap-sub*(1)) and *mocap-ctl*(1) a single endpoint for all
of them. Clients connect to the hub exactly as to one daemon.

*Data.* The hub runs libzmq's *zmq_proxy_steerable*(3): an XSUB socket connected to every
daemon's publish endpoint, an XPUB bound on the hub's. Messages pass unchanged, each in the
order its daemon published it. Subscriptions flow upstream to every daemon, each subscribe
and unsubscribe (*ZMQ_XPUB_VERBOSER*), so a daemon still computes a marker's spectrum only
while someone holds its topic, and still sends *stream.*_S_ to a subscriber that joins. Each
daemon's *stats* message arrives on its own (one per daemon per second).

*Liveness.* Every *poll_ms* the hub asks each daemon's control endpoint for *streams*,
then *status*, and listens to its *event.* topic (start and end of its streams as they
happen). A daemon that gives no reply within *timeout_ms*, or whose publish connection
closes (a crashed daemon closes it at once), is *down*: the hub publishes an *event* of
kind *end* for each of its streams (detail "mocap-hub: daemon 'NAME' ... is gone"), and
the other daemons go on untouched. A daemon that stops cleanly publishes its own end events
first; the hub adds none. The hub keeps polling a daemon that is down; when it answers
again it is *up* and its streams come through as before (no restart of the hub).

*Conflicts.* A stream name run by two daemons at once is reported once, as an *event* of
kind *conflict* on *event.*_S_; subscribers get both streams' messages interleaved, and
control requests go to the daemon that has run the stream longer.

*Control.* The hub's REP endpoint answers *status* (the hub's own fields, the sums of
*published* and *rejected_unrouted*, and per daemon: name, endpoints, state up, down or
unknown, its stream count and its last *status* reply) and *streams* (every daemon's
*streams* entries, each with a *"daemon"* field), both from the last poll. *config*,
*reset*, *profile* and *suggest* with a *"stream"* go, unchanged, to the daemon running the
stream, and its reply comes back unchanged; one without *"stream"* is refused with an error
naming the field. A routed request waits up to *timeout_ms* for the daemon's reply; the
hub's control and polls wait meanwhile, its data path does not. The hub's events have the
shape of mocapd's (*PROTOCOL.md*), with the hub's own count *n* per topic.

# OPTIONS

*-c*, *--config* _FILE_
	Read the JSON config _FILE_ (below).

*-d*, *--daemon* [_NAME_=]_PUBLISH_,_CONTROL_
	Front one more daemon, by its publish and control endpoints (after those of the
	config). Repeatable. _NAME_ defaults to d1, d2, ...

*--publish* _EP_, *--control* _EP_
	The hub's own endpoints (*tcp://*, *ipc://* or *inproc://*), instead of the config's.
	Defaults: *tcp://127.0.0.1:5581* (publish, XPUB) and *tcp://127.0.0.1:5582*
	(control, REP).

*--check-config*
	Load the config and the options, print "mocap-hub: FILE: ok, N daemon(s)" or the first
	problem, and exit 0 or 1.

*-v*, *--verbose*
	Also log debug messages.

*-h*, *--help*, *-V*, *--version*
	Print the usage or the version and exit.

# CONFIG FILE

A JSON object; every key is optional, an unknown key is an error that names it. A syntax
error is reported as _FILE_:_line_:_column_, a bad value by its field
(*daemons[1].publish*).

```
{"publish": "tcp://127.0.0.1:5581",
 "control": "tcp://127.0.0.1:5582",
 "daemons": [
   {"name": "room1", "publish": "tcp://10.0.0.11:5571", "control": "tcp://10.0.0.11:5572",
    "server_key": "room1.pub"},
   {"name": "room2", "publish": "tcp://10.0.0.12:5571", "control": "tcp://10.0.0.12:5572",
    "server_key": "room2.pub"}],
 "security": {"server_key": "hub.key", "clients": "hub-clients.keys"},
 "poll_ms": 200,
 "timeout_ms": 1000}
```

*daemons*
	1 to 64 objects with *publish* and *control* (required), *name* (1 to 63 letters,
	digits, underscores, hyphens or dots; default d1, d2, ...) and *server\_key* (the
	daemon's public key file, see SECURITY). Names and endpoints must be unique.

*poll\_ms*, *timeout\_ms*
	Poll period and reply timeout, 10 to 60000 ms (defaults 200 and 1000).

*security*, *insecure*
	The same object and flag as in *mocapd.conf*(5), read by the same code (same keys,
	same messages): see SECURITY.

# SECURITY

Without *security* every endpoint, the hub's and its daemons', must be local (*ipc://*,
*inproc://*, *tcp://* on 127.x.y.z, [::1] or localhost); otherwise the hub exits 1 at
start with one line naming it, e.g. "publish endpoint tcp://0.0.0.0:5581 is not loopback or
ipc: refusing to run it without "security" (CURVE keys) in the config, or "insecure":
true", before it binds or connects anything. *"insecure": true* allows them in plaintext.

With *security* the hub is a CURVE server as *mocapd* is: *security.server\_key* is its key
pair, *security.clients* its allowed clients with roles (relative paths against
*$CREDENTIALS\_DIRECTORY*, else the config file's directory). Its publish socket admits
*read* and *admin* keys; its control socket *read* (*status*, *streams*, *config* get,
*profile*, *suggest*) and *admin* (also *config* set and *reset*). The hub checks its
client's role before routing: a *read* key's *config* set or *reset* gets the same
*"ok":false* reply as from *mocapd* and never reaches the daemon. Unknown keys, wrong
roles, plain clients and wrong server keys get no data and no reply; each refusal is
counted in the hub's *status* (*"refused"*, by reason: unknown\_key, wrong\_role,
not\_curve, bad\_handshake, request\_role) and logged once per peer.

The hub is also a CURVE client of its daemons, with the same key pair: each daemon's
public key comes from its *daemons[].server\_key*, else from *security.upstream\_key*
(as *mocapd*'s for its upstreams: one key for daemons that share it). List the hub's
public key as *admin* in every daemon's clients file: it subscribes (needs *read*) and
routes *config* set and *reset* (needs *admin*); the roles of the people behind the hub
are the hub's to enforce, as above. A daemon that is not local needs a server key (or
*insecure*); a *server\_key* without *security* is an error.

# FEEDERS

*mocap-feed*(1) with several *--endpoint*s (repeated, or comma-separated) sends each
stream to one daemon, picked by rendezvous hashing of the stream name (*PROTOCOL.md*,
"Several daemons"): the same name always goes to the same daemon of the same list.

# SIGNALS

*SIGTERM*, *SIGINT* stop the hub. *SIGHUP* is logged and ignored (restart to change the
daemons or the keys: unlike *mocapd*, the hub does not reread *security.clients* on
SIGHUP).

# SYSTEMD

The unit *mocap-hub.service* runs it with _Type=notify_, a 10 s watchdog, _DynamicUser=yes_
and the sandbox of *mocapd.service*, with *--config* _SYSCONFDIR/mocapd/mocap-hub.json_
(write that file first: the hub refuses to start without a daemon to front). CURVE keys go in
_SYSCONFDIR/mocapd/hub-keys_ (mode 0700): _LoadCredential=_ hands each file to the hub as
*$CREDENTIALS\_DIRECTORY*/mocap-hub\_FILE, where relative key paths of the config resolve.

# EXIT STATUS

0 after a clean stop, 1 on a runtime or config error, 2 on a usage error.

# EXAMPLES

Three daemons on one machine, one dashboard for all:

	mocap-hub --daemon a=ipc:///run/mocapd/a-pub,ipc:///run/mocapd/a-ctl \\++
	          --daemon b=ipc:///run/mocapd/b-pub,ipc:///run/mocapd/b-ctl &++
mocap-web --endpoint tcp://127.0.0.1:5581 --control tcp://127.0.0.1:5582

# SEE ALSO

*mocapd*(8), *mocap-feed*(1), *mocap-sub*(1), *mocap-ctl*(1), *mocap-web*(1), *zmq_proxy*(3)
