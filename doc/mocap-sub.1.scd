mocap-sub(1)

# NAME

mocap-sub - subscribe to mocapd's published messages, print or record them

# SYNOPSIS

*mocap-sub* [*--endpoint* _EP_] [*--topic* _PREFIX_]... [*--count* _N_] [*--duration* _S_] [*--until-end*] [*--ndjson* | *--csv* | *--elan* _DIR_ [*--eaf*] | *--human*] [*--tier* live|settled] [*--hwm* _N_] [*-o* _FILE_]

# DESCRIPTION

*mocap-sub* connects a ZeroMQ SUB socket to the publish endpoint of *mocapd*(8),
subscribes to the given topic prefixes (all topics by default) and writes what arrives.
Topics are *stream.*_S_, *frame.*_S_ (live tier), *settled.*_S_, *bands.*_S_,
*spectrum.*_S_*.*_MARKER_, *event.*_S_ and *stats*; ZeroMQ filters by prefix, so
*frame.* is the live tier of every stream, and *spectrum.s1.RightHand* also matches
*spectrum.s1.RightHandIndex1*. The daemon computes a marker's spectrum only while
someone subscribes to its topic, and subscribing to all topics asks for the spectrum of
every marker.

The receive queue is unlimited by default, so a recorder that falls behind for a
while (a slow disk, a paused pipe) loses nothing as long as the daemon's own queue of
*limits.publish_hwm* (default 100000) messages per subscriber is not exceeded. Output is flushed whenever no message is
waiting, so a live reader sees every line at once.

With *-o* _FILE_ (NDJSON or CSV) every line reaches the file as it is written (one
write per line): a crash or *kill -9* leaves whole lines and loses at most the message
being written, which may be left torn as the file's last line (Linux ends a write that
spans pages early when the process is killed); a full disk ends the run with "mocap-sub: writing FILE: No space left on
device" and exit status 1. *--elan* is crash-safe too: its CSV gets every row as it is
written, and _STREAM_tsconf.xml_ (and _STREAM.eaf_) are complete from the start and the
tsconf is rewritten (a temporary file renamed over it) after each second of rows, so after
a *kill -9* every file parses and the CSV holds every row received; only the track ranges
of the last second's rows may be missing from the tsconf. A full disk: "mocap-sub: writing
DIR/STREAM.csv: No space left on device", exit status 1.

A jump in the *seq* of a frame. or settled. topic (frames the daemon never published to
us, e.g. across a daemon restart: mocap-sub reconnects by itself) is reported on standard
error when it happens:

	mocap-sub: frame.s1: frames 660..661 missing (2)

At exit, gaps in each topic's message counter *n* are reported on standard error, one
line per topic that missed messages:

	mocap-sub: frame.s1: 3 of 1203 messages missed

# OUTPUT FORMATS

*--ndjson* (the default when the output is not a terminal)
	One line per message: {"topic":"<topic>","msg":<the message bytes as received>}.
	This is exactly the line format of *mocap-clean --ndjson*: recording a stream
	replayed by *mocap-feed*(1) gives the same lines as *mocap-clean* of the file
	(apart from *stats*, which only the daemon has, and *stream* messages the daemon
	re-publishes with a new *n* when another subscriber joins).

*--human* (the default on a terminal)
	One short line per message, for example

	frame.s1  seq 15  t 0.125  RightHand 1.2 3.4 5.6 mm  speed 12.3 mm/s  (+19 markers)

	(the first marker present; bands show its three region RMS values, spectra their
	peak, events their kind and detail, stats the counters per stream).

*--csv*
	One row per frame message of the tier chosen by *--tier* (default settled): the
	columns of *mocap-clean --csv*: time, then per marker _x_, _y_, _z_, _speed_,
	_accel_; empty cells for null. The marker names come from the *stream.*_S_ message,
	which the daemon sends to every new subscriber at once. The first stream seen is
	recorded; frames of other streams are ignored (with one notice), and frames that
	arrive before their stream message are skipped (counted at exit). The numbers are
	the published ones (12 significant digits), written as *mocap-clean* writes them,
	so rows are identical to *mocap-clean --csv*'s.

*--elan* _DIR_
	Files for ELAN, written with the project's ELAN writer as *mocap-clean --elan*
	writes them: _DIR/STREAM.csv_ (time, then per marker x, y, z, speed, change of
	speed, 6 fixed decimals), _DIR/STREAM_tsconf.xml_ and, with *--eaf*,
	_DIR/STREAM.eaf_. _DIR_ is made, with its missing parents, as *mkdir -p* would
	(a file in the way is an error, exit 1). They are written in place as frames come
	(an existing recording of the same stream is overwritten); see above. Because the wire carries 12 significant digits, a cell can differ from
	*mocap-clean --elan* of the same file by one unit of the 6th decimal.

# OPTIONS

*-e*, *--endpoint* _EP_
	The daemon's publish endpoint (default *tcp://127.0.0.1:5571*).

*--server-key* _FILE_
	Use CURVE (encryption and authentication, *mocapd.conf*(5) "SECURITY"): _FILE_
	holds the daemon's public key as a line "public _KEY_" (the *.pub* file *mocap-ctl
	keygen* writes beside the daemon's key pair). Needs *--key*.

*--key* _FILE_
	This client's key pair (lines "public _KEY_" and "secret _KEY_", mode 0600 or
	stricter: a file group or others may read is refused). Its public key must be listed
	in the daemon's *security.clients* with a role that admits the publish socket (*read* or *admin*). Without one, or
	with the wrong server key, the daemon answers nothing.

*-t*, *--topic* _PREFIX_
	Subscribe to this topic prefix (repeatable, up to 64). Default: all topics; with
	*--csv* and *--elan*, *settled.* or *frame.* after *--tier*.

*-c*, *--count* _N_
	Stop after N messages of the subscribed topics.

*-d*, *--duration* _S_
	Stop after S seconds.

*-u*, *--until-end*
	Stop once every stream seen on the subscribed topics has sent its *end* event
	(*event.*_S_ is subscribed for this when the topics do not cover it; those events
	are not written unless subscribed). A recorder that overflows its queue (see
	*--hwm*) can miss the *end* event itself; combine with *--duration* to be safe.

*--tier* live|settled
	The tier of *--csv* and *--elan* (default settled).

*--hwm* _N_
	Receive queue limit in messages (ZMQ_RCVHWM; default 0, unlimited).

*-o*, *--output* _FILE_
	Write to _FILE_ instead of standard output.

*-h*, *--help*, *-V*, *--version*
	Print the usage or the version and exit.

# SIGNALS

*SIGINT*, *SIGTERM*: stop after the message being written, flush and close the output
(a recording always ends with a complete line), report missed messages, exit 0.

# EXIT STATUS

0 ok (also after a signal), 1 on a runtime error (output not writable, socket error),
2 on a usage error. Errors are one line on standard error.

# EXAMPLES

Watch everything of stream s1 on a terminal:

	mocap-sub --topic frame.s1 --topic event.s1

Record a session until it ends, as the daemon published it:

	mocap-sub --ndjson --until-end -o session.ndjson

The settled tier of one stream for a spreadsheet, and files for ELAN:

	mocap-sub --csv --topic settled.s1 --until-end -o s1.csv++
mocap-sub --elan annotations/ --eaf --until-end

# SEE ALSO

*mocapd*(8), *mocap-feed*(1), *mocap-ctl*(1), *mocap-clean*(1)
