mocapd(8)

# NAME

mocapd - clean motion-capture marker streams live and publish them over ZeroMQ

# SYNOPSIS

*mocapd* [*--config* _FILE_] [*--ingest* _EP_] [*--publish* _EP_] [*--control* _EP_] [*--workers* _N_] [*--check-config*] [*-v*]

# DESCRIPTION

*mocapd* receives marker positions from feeders (such as *mocap-feed*(1) or a live
capture system), cleans every marker with Butterworth filters and publishes, per
stream:

- the causal (*live*) tier, two frames behind the input: cleaned positions, speed and
  change of speed (central differences), and the raw input with its derivatives;
- the zero-phase (*settled*) tier, a fixed latency later, equal to
  *scipy.signal.sosfiltfilt* of each gap-free run at every sample, both edges included
  (a run's tail comes out when it ends);
- frequency bands of a sliding DFT (region 1: linguistic movement up to the joint
  class's cut-off; region 2: living-body micro-motion up to _noise_floor_hz_; region 3:
  equipment noise above it), and the amplitude spectrum of a marker while someone
  subscribes to it;
- events (start, end, gaps, fills, resets, unknown classes, rejected input) and, every
  second, counters.

The same engine runs offline in *mocap-clean*(1): for the same input and config both give
identical messages.

# OPTIONS

*-c*, *--config* _FILE_
	Read the JSON config file _FILE_ (see *mocapd.conf*(5)). Without it the built-in
	defaults apply.

*--ingest* _EP_, *--publish* _EP_, *--control* _EP_
	Bind this ZeroMQ endpoint (*tcp://*, *ipc://* or *inproc://*) instead of the
	config's. Defaults: *tcp://127.0.0.1:5570* (ingest, PULL), *tcp://127.0.0.1:5571*
	(publish, XPUB), *tcp://127.0.0.1:5572* (control, REP). A non-local endpoint (not
	*ipc://* nor tcp on 127.x.y.z, [::1] or localhost) needs *security* (CURVE keys)
	or *"insecure": true* in the config, see *mocapd.conf*(5) "SECURITY"; otherwise
	mocapd exits 1 with one line naming the endpoint.

*--workers* _N_
	Engine threads, 1 to 8 (default: the number of CPUs, at most 8). A stream starts on
	the I/O thread, so its frames are parsed, cleaned and published without a thread
	hop; when its input outruns that thread (a backlog of 64 messages) and its own
	declared rate, it moves to the least loaded engine thread, and comes back after a
	second of input at real time. A stream paced in real time stays where it is even when
	other input holds the I/O thread up. A stream of 256 markers or more starts on an
	engine thread and stays there. *mocap-ctl streams* shows where each stream runs (-1:
	the I/O thread).

*--check-config*
	Load the config, print "mocapd: FILE: ok" or the first problem (naming file:line or
	the key), and exit 0 or 1. Also applies the non-local endpoint rule (with *--ingest*,
	*--publish*, *--control*) and reads the *security* key files, binding nothing.

*-v*, *--verbose*
	Also log debug messages (each rejected message).

*-h*, *--help*, *-V*, *--version*
	Print the usage or the version and exit.

# SOCKETS AND MESSAGES

Feeders PUSH one JSON object per message to the ingest endpoint: a *stream* message
(name, rate, markers), then *frame* messages (seq, optional t, one [x,y,z] or null per
marker, in millimetres), then *end*. Subscribers SUB to the publish endpoint with topic
prefixes: *stream.*_S_, *frame.*_S_, *settled.*_S_, *bands.*_S_,
*spectrum.*_S_*.*_MARKER_, *event.*_S_ and *stats*. Every published message is two
frames, [topic, JSON], and carries a per-topic counter *n* from 1, so a subscriber can
tell what it missed (*mocap-sub*(1) reports it). Control requests go to the REP socket
(*mocap-ctl*(1)). The complete protocol, with every field, is in *PROTOCOL.md*
(installed under _/usr/share/doc/mocapd/_ or the prefix's datadir).

Bad input never stops the daemon: a refused message is counted and answered with an
*event* of kind *rejected* whose detail names the field at fault.

A stream that sends nothing for *idle_timeout_s* seconds (default 10) is ended, as if
it had sent *end*: the settled tail is flushed and an *end* event published.

The publish socket queues up to *limits.publish_hwm* (default 100000) messages per
subscriber; a subscriber that falls further behind loses messages (it sees gaps in *n*).
Subscribers that stop reading are named, once a second, in the stats message's
*subscribers* (with an upper bound of what each missed), and each holds at most that many
messages of the daemon's memory.

# SIGNALS

*SIGHUP*
	Reload the config file. New streams use the new settings; running streams keep
	theirs; endpoint changes need a restart. A config that fails to load is reported
	and the old one kept. With *security*, the *clients* list is reread: new
	connections use it, connections already made keep their role until they close
	(CURVE is checked at the handshake only); a list that fails to load is reported
	(file:line) and the old one kept. A new server key pair needs a restart (the log
	line says so).

*SIGTERM*, *SIGINT*
	Flush every stream (settled tails and *end* events are published) and exit.

# SYSTEMD

The unit *mocapd.service* runs the daemon with _Type=notify_ (READY=1 once the
sockets are bound), a 10 s watchdog, _DynamicUser=yes_ and a strict sandbox
(loopback and UNIX sockets only, read-only system, no capabilities), with
*--config* _SYSCONFDIR/mocapd/mocapd.json_. *systemctl reload mocapd* sends SIGHUP.
Its *RuntimeDirectory* is _/run/mocapd_ for *ipc://* endpoints; the unit keeps that
directory's sockets private to the service (UMask=0077), so clients of other users
need a drop-in (for example UMask=0000). Binding beyond loopback also needs a drop-in
that widens _IPAddressAllow=_, and *security* in the config. CURVE keys come from
_SYSCONFDIR/mocapd/keys/_ through *LoadCredential=mocapd:...*: the file server.key there
is $CREDENTIALS\_DIRECTORY/mocapd\_server.key for the service, and a relative key path in
the config resolves against that directory. *systemd-analyze security* rates the unit
0.9 (SAFE).

# LOGGING

Messages go to standard error, one line each: "mocapd: LEVEL: text" on a terminal,
with a "<N>" syslog priority prefix otherwise (journald reads it).

# EXIT STATUS

0 after a clean shutdown, 1 on a runtime error (an endpoint that cannot be bound, a
config that does not load, a non-local endpoint without *security*, a bad key file), 2 on
a usage error.

# EXAMPLES

Run with the defaults and watch the live tier of every stream:

	mocapd &++
mocap-sub --topic frame.

Test a config before reloading it:

	mocapd --check-config --config /etc/mocapd/mocapd.json && systemctl reload mocapd

# SEE ALSO

*mocapd.conf*(5), *mocap-feed*(1), *mocap-sub*(1), *mocap-ctl*(1), *mocap-clean*(1),
*mocap-synth*(1), *mocap-convert*(1)
