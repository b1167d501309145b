mocap-web(1)

# NAME

mocap-web - live browser dashboard for mocapd

# SYNOPSIS

*mocap-web* [*--endpoint* _EP_] [*--control* _EP_] [*--listen* _ADDR:PORT_] [*--web-root* _DIR_] [*--allow-origin* _ORIGIN_]... [*-v*]

# DESCRIPTION

*mocap-web* serves the dashboard page and relays *mocapd*(8)'s topics to each browser tab over
WebSocket. Every tab subscribes only to what it shows, so the daemon computes spectrum rows only
while someone looks at a spectrum or heatmap panel. Each tab has a bounded queue (1024 messages
or 8 MiB; newest data wins, drops are counted and shown); a slow tab never slows the bridge or
the daemon. Control calls from the page (a marker's cut-off slider, its class) go through the
bridge to the daemon's control endpoint.

The page shows, for the chosen stream and marker: (a) position per axis, raw vs live vs
settled; (b) speed and (c) change of speed, raw vs clean; (d) the amplitude spectrum with
regions 1, 2 and 3 shaded and the cut-off and 12 Hz lines; (e) a scrolling heatmap of the
spectrum (log colour scale); (f) the amplitude at the probe frequency over time; (g) region-2
RMS of every marker; (h) the stream's stats and the event log; (i) the body in 3D: every marker
of the newest frame (raw input overlaid, segments along the skeleton, colour by class, speed or
region-2 RMS; drag to turn, wheel to zoom, double-click to reset, click a marker to choose it;
gap-filled samples as rings, missing markers not drawn; the up axis found or chosen).

When the daemon restarts, mocap-web reconnects by itself (every 10 ms) and prints each jump in
a frame. or settled. topic's *seq* on standard error: "mocap-web: frame.s1: frames 660..661
missing (2)"; the page's event log shows the daemon's *restart* event with its *lost* count.

*mocap-clean*(1) *--report* _OUT.html_ _FILE_ writes the same panels for a whole recording into
one self-contained HTML file.

# OPTIONS

*-e*, *--endpoint* _EP_
	The daemon's publish endpoint (default tcp://127.0.0.1:5571).

*--server-key* _FILE_
	Use CURVE (encryption and authentication, *mocapd.conf*(5) "SECURITY"): _FILE_
	holds the daemon's public key as a line "public _KEY_" (the *.pub* file *mocap-ctl
	keygen* writes beside the daemon's key pair). Needs *--key*.

*--key* _FILE_
	This client's key pair (lines "public _KEY_" and "secret _KEY_", mode 0600 or
	stricter: a file group or others may read is refused). Its public key must be listed
	in the daemon's *security.clients* with a role that admits the publish and control sockets (*read*; *admin* for changes from the page). Without one, or
	with the wrong server key, the daemon answers nothing: mocap-web then says so in one
	stderr line naming the endpoint ("... refused this client's CURVE key ..." or "the
	CURVE handshake with ... failed: wrong --server-key ..."; once, until a handshake
	succeeds) and counts the failed handshakes as "handshake_failed" in the bridge message.

*-c*, *--control* _EP_
	The daemon's control endpoint (default tcp://127.0.0.1:5572).

*-l*, *--listen* _ADDR:PORT_
	The HTTP address (default 127.0.0.1:8080; port 0 picks a free one). The first line
	printed is "mocap-web: listening on http://ADDR:PORT/". Keep it on loopback: the
	bridge has no authentication and anyone reaching it can change cut-offs.

*-w*, *--web-root* _DIR_
	The page's files (default the installed share/mocapd/web, or the source tree's
	client/web when run from the build directory).

*-o*, *--allow-origin* _ORIGIN_
	Also accept WebSocket connections from pages of _ORIGIN_ (scheme://host[:port], such
	as http://lab-pc:8080; repeatable, up to 32). A browser sends the page's origin with
	every WebSocket upgrade; by default only the dashboard's own origin is accepted: the
	listen address, plus localhost, 127.0.0.1 and [::1] when listening on loopback (and the
	host name when listening on 0.0.0.0). Any other page is refused before the upgrade,
	so a web site open in another tab cannot drive the daemon through the dashboard. An
	upgrade without an Origin header (not a browser) is accepted. The first 20 refusals
	are logged with the origin; all are counted as "refused_origins" in the bridge
	message. *'\*'* accepts every page (unsafe).

*-v*, *--verbose*
	Log tabs opening and closing.

*-h*, *--help*, *-V*, *--version*
	Help and version.

# BROWSER PROTOCOL

A tab sends {"op":"sub","topics":[...]} (its whole topic set), {"op":"ctl","id":N,"req":{...}}
(status, streams, config, reset, profile, suggest) or {"op":"ping","id":N}; it receives
{"topic":"<topic>","msg":<the daemon's JSON>} for relayed messages, and hello, subscribed, ctl,
error, pong and a bridge counters message each second. Bad input (not JSON, binary frames,
unknown op or command, an unknown topic, more than 32 topics, a message over 256 KiB) is answered
with {"type":"error",...} to that tab only. The bridge message counts, besides the tab's own
figures, "refused_origins": WebSocket upgrades refused for their Origin, and
"handshake_failed": CURVE handshakes the daemon refused (see *--key*).

# EXIT STATUS

0 ok, 1 runtime error, 2 usage error.

# SEE ALSO

*mocapd*(8), *mocap-clean*(1), *mocap-sub*(1)
