mocap-feed(1)

# NAME

mocap-feed - replay a motion-capture recording into mocapd

# SYNOPSIS

*mocap-feed* [*--endpoint* _EP_] [*--stream* _NAME_] [*--speed* _X_ | *--fast*] [*--loop*] [*--dry-run*] [*--format* _F_] [*--rate* _HZ_] [*--units* _U_] [*--dejitter*] _FILE_

# DESCRIPTION

*mocap-feed* reads _FILE_ (marker CSV, HTR or GTR, BVH, TRC or C3D; see *mocap-convert*(1))
and sends it to the ingest endpoint of *mocapd*(8) as a live capture system would: one
*stream* message (stream name, rate, marker names, units "mm", and the skeleton's
parents when the format has them), every frame as

	{"v":1,"type":"frame","stream":S,"seq":i,"t":T,"pos":[[x,y,z],null,...]}

and finally *end*. _seq_ counts from 0; _t_ is the file's time of the frame; a marker
with any missing coordinate is null. Numbers are written losslessly (the shortest of
15, 16 or 17 significant digits that reads back to the same double), so the daemon
computes exactly what *mocap-clean*(1) computes from the same file, and a recording of
the daemon's output equals *mocap-clean*'s output byte for byte.

Frames are paced to the file's rate (times *--speed*) against absolute deadlines
(*clock_nanosleep*(2) on CLOCK_MONOTONIC, TIMER_ABSTIME), so late wake-ups never
accumulate into drift. Sending uses a ZeroMQ PUSH socket with blocking sends: when the
daemon is slower than the feeder, the feeder waits; nothing is dropped. Up to 1000
messages are queued, and only on a live connection (ZMQ_IMMEDIATE): without a daemon a
send blocks, and after 2 s the feeder says "waiting for the daemon at EP" once and keeps
waiting. At exit, queued messages get 10 s to reach the daemon; the final *end* must be
taken within 10 s (2 s after a signal), else the feeder exits 1 with "no daemon took
the messages at EP".

When the daemon goes away and comes back on the same endpoint (a crash and a restart), the
feeder sees it on its socket monitor, says so on standard error, and 100 ms after the
reconnection sends its stream message again with "resume_after" (its last frame's seq)
before the next frame: the stream resumes by itself and the daemon publishes an event of
kind *restart* with the frames lost (proto/PROTOCOL.md, "Restart").

# OPTIONS

*-e*, *--endpoint* _EP_
	The daemon's ingest endpoint (default *tcp://127.0.0.1:5570*). Several daemons:
	repeat the option or give _EP_,_EP_,... (at most 64): the stream goes to one of them,
	picked by rendezvous hashing of the stream name (FNV-1a 64; the rule is in
	proto/PROTOCOL.md, "Several daemons"), so a name always lands on the same daemon of the
	same list. *mocap-hub*(8) then shows all of them as one.

*--server-key* _FILE_
	Use CURVE (encryption and authentication, *mocapd.conf*(5) "SECURITY"): _FILE_
	holds the daemon's public key as a line "public _KEY_" (the *.pub* file *mocap-ctl
	keygen* writes beside the daemon's key pair). Needs *--key*.

*--key* _FILE_
	This client's key pair (lines "public _KEY_" and "secret _KEY_", mode 0600 or
	stricter: a file group or others may read is refused). Its public key must be listed
	in the daemon's *security.clients* with a role that admits ingest (*feed* or *admin*). Without one, or
	with the wrong server key, the daemon answers nothing.

*-s*, *--stream* _NAME_
	Stream name: 1 to 100 characters of A-Z a-z 0-9 _ -. Default: the file's base name
	without its last extension, every other character replaced by _ ("take 3.v2.htr"
	gives "take_3_v2"), the same name *mocap-clean* uses.

*--speed* _X_
	Play X times real time (default 1; 0.5 is half speed).

*--fast*
	No pacing: send as fast as the daemon accepts the frames.

*--loop*
	Start over at the end of the file, forever (until a signal). _seq_ keeps counting
	across repetitions, and _t_ is then _seq_ / rate for every frame, so time keeps
	growing.

*-n*, *--dry-run*
	Print the messages to standard output, one per line, instead of sending them:
	exactly the bytes a real run would send. Paced like a real run unless *--fast* is
	given.

*--format* _F_
	Input format: csv, htr, gtr, bvh, trc, c3d or xdf (default: detected from the content,
	then the extension). For XDF, *--stream* _NAME_ also picks the LSL stream to read.

*--units* mm|cm|m|in
	Unit of a file that declares none (BVH, marker CSV, an XDF stream without <unit>);
	default mm. Files that declare their unit keep it. A skeleton outside 1.2-2.2 m tall
	or markers spread over more than 20 m in the assumed unit give a warning on stderr.

*--dejitter*
	XDF: replace a regular stream's time stamps by their least-squares line per run
	without a break (pyxdf's dejitter). Off by default, so dropped samples stay gaps.

*--rate* _HZ_
	Frame rate, overriding the file's (for a marker CSV the rate is otherwise
	(rows-1)/(t_last-t_first)).

*-h*, *--help*, *-V*, *--version*
	Print the usage or the version and exit.

# SIGNALS

*SIGINT*, *SIGTERM*: stop sending frames, send *end* (the daemon flushes the stream),
and exit 0. A feeder killed with SIGKILL sends no *end*; the daemon ends the stream after
its idle timeout (*idle_timeout_s*, default 10 s).

# EXIT STATUS

0 when the file was sent (or a signal stopped it), 1 on bad input ("mocap-feed:
FILE:LINE: what") or a transport error, 2 on a usage error. Errors are one line on
standard error.

# EXAMPLES

Replay a session in real time:

	mocap-feed session12.htr

Four times real time into a daemon on a UNIX socket, as stream "s1":

	mocap-feed --endpoint ipc:///run/mocapd/ingest --stream s1 --speed 4 take.c3d

Look at the first frames that would be sent:

	mocap-feed --dry-run --fast take.csv | head -3

# SEE ALSO

*mocapd*(8), *mocap-sub*(1), *mocap-ctl*(1), *mocap-clean*(1), *mocap-synth*(1)
