mocap-ctl(1)

# NAME

mocap-ctl - operate a running mocapd

# SYNOPSIS

*mocap-ctl* [*--endpoint* _EP_] [*--timeout* _MS_] [*--json*] [*--server-key* _FILE_ *--key* _FILE_] _COMMAND_ [_ARG_...]

# DESCRIPTION

*mocap-ctl* sends one control request to the REP endpoint of *mocapd*(8) and prints the
reply: tables and key/value lines by default, or the daemon's JSON as is with *--json*.
The daemon answers {"ok":true,...} or {"ok":false,"error":"..."}; an error is printed
as "mocap-ctl: <the daemon's message>" (it names the field at fault).

# COMMANDS

*status*
	Version, uptime, open streams, worker threads, endpoints, messages published and
	ingest messages for no known stream.

*streams*
	One row per open stream: rate, markers, frames in, live frames out, rejected
	messages, gap-filled samples, missing seq numbers, worker (-1: the I/O thread).

*config* (or *config get*)
	The daemon's effective configuration as indented JSON, the layout of
	*mocapd.conf*(5); the output loads back unchanged.

*config get* _STREAM_ _MARKER_
	Class, cut-off (Hz) and DC group delay (s) of one marker.

*config set* _STREAM_ _MARKER_ *cutoff_hz* _VALUE_ | *class* _NAME_ [...]
	Change a marker at run time (both keys may be given). Its filter is redesigned and
	restarts from steady state at its last live output (the position stays continuous),
	and the daemon publishes a new *stream.*_S_ message; the settled latency does not
	change. Prints the marker as *config get* does.

*reset* _STREAM_
	Restart every marker of the stream from steady state.

*profile* _STREAM_
	The region-2 profile: per marker its class, cut-off and mean region-2 RMS (mm) over
	all bands so far ("-" before the first), the input of *mocap-enliven*.

*keygen* _OUT_
	Write a new CURVE key pair (Z85, as *zmq_curve_keypair*(3)): _OUT_ with a "public
	_KEY_" and a "secret _KEY_" line, mode 0600, and _OUT_*.pub* with the public line only,
	mode 0644, to hand to the other side (the daemon's *security.clients* with a role, or
	clients' *--server-key*). Prints the public line. Refuses to overwrite either file
	(exit 1). Talks to no daemon.

*suggest* _STREAM_
	Residual-analysis cut-offs (as *mocap-clean --suggest-cutoffs*) over the stream's
	last 10 s of raw input: per marker and class the current and the suggested cut-off,
	the noise RMS and the share of power below it. The stream's frames wait while the
	daemon computes it (about 0.1 s for 58 markers at 120 Hz).

# OPTIONS

*-e*, *--endpoint* _EP_
	The daemon's control endpoint (default *tcp://127.0.0.1:5572*).

*--server-key* _FILE_
	Use CURVE (encryption and authentication, *mocapd.conf*(5) "SECURITY"): _FILE_
	holds the daemon's public key as a line "public _KEY_" (the *.pub* file *mocap-ctl
	keygen* writes beside the daemon's key pair). Needs *--key*.

*--key* _FILE_
	This client's key pair (lines "public _KEY_" and "secret _KEY_", mode 0600 or
	stricter: a file group or others may read is refused). Its public key must be listed
	in the daemon's *security.clients* with a role that admits control (*read*; *config set* and *reset* need *admin*). Without one, or
	with the wrong server key, the daemon answers nothing.

*-t*, *--timeout* _MS_
	Wait this long for the reply (default 3000, at most 3600000). Without a reply in
	time: "mocap-ctl: no reply within MS ms from EP", exit 1. The socket is closed
	with ZMQ_LINGER 0, so an absent daemon never keeps the command waiting longer.

*-j*, *--json*
	Print the reply exactly as received, on one line (also for ok:false replies).

*-h*, *--help*, *-V*, *--version*
	Print the usage or the version and exit.

# EXIT STATUS

0 when the daemon answered ok, 1 when it answered ok:false or did not answer within
the timeout, 2 on a usage error (unknown command, wrong arguments).

# EXAMPLES

	mocap-ctl status++
mocap-ctl streams++
mocap-ctl config set s1 RWRA cutoff_hz 3++
mocap-ctl config set s1 M3 class wrist++
mocap-ctl --json profile s1 > s1-profile.json

# SEE ALSO

*mocapd*(8), *mocapd.conf*(5), *mocap-sub*(1), *mocap-feed*(1)
