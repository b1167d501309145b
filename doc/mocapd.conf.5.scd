mocapd.conf(5)

# NAME

mocapd.conf - configuration file of mocapd and mocap-clean

# SYNOPSIS

_/etc/mocapd/mocapd.json_ (the systemd unit's *--config*), or any file given to
*mocapd --config* _FILE_ or *mocap-clean --config* _FILE_.

# DESCRIPTION

One JSON object. Every key is optional; a missing key keeps its default. The same file
drives *mocapd*(8) and *mocap-clean*(1), so offline and live results agree. The shipped
_mocapd.json_ lists every key at its default value.

Parsing is strict, and an error is one line naming the place:

- an unknown key names its full path: "config.json: unknown key 'sdft.windw_s'";
- a wrong type names the key and the type: "'filter.order' must be an integer (got a
  string)";
- an out-of-range value names the key: "'filter.order' must be 1..8 (got 9)";
- a JSON syntax error names file:line:column;
- an empty file, a top level that is not an object and duplicate keys are errors too.

A failed load leaves the previous configuration untouched: on *SIGHUP* the daemon keeps
running on it. Check a file with *mocapd --check-config --config* _FILE_.

# ENDPOINTS

Endpoint strings start with *tcp://*, *ipc://* or *inproc://*, followed by an address,
and are shorter than 256 bytes. The command-line options *--ingest*, *--publish* and
*--control* of *mocapd* override these keys. Endpoint changes take effect at a restart,
not on *SIGHUP*.

*ingest* (string or array of 1 to 8 strings; default ["tcp://127.0.0.1:5570"])
	PULL endpoints to bind; feeders PUSH ingest messages there.

*publish* (string; default "tcp://127.0.0.1:5571")
	XPUB endpoint to bind; subscribers receive [topic, JSON] messages.

*control* (string; default "tcp://127.0.0.1:5572")
	REP endpoint to bind for control requests (*mocap-ctl*(1)).

*subscribe* (array of 0 to 8 strings; default [])
	External PUB endpoints the daemon SUB-connects to (all topics) to receive ingest
	messages from.

*idle_timeout_s* (number >= 0; default 10)
	A stream without input for this long is ended (settled tail flushed, *end*
	event). 0 = never.

# FILTERS AND JOINT CLASSES

*filter.order* (integer 1 to 8; default 2)
	Butterworth order N of every marker's low-pass filter.

*filter.method* ("iir" or "fft"; default "iir")
	How the settled tier cleans: "iir", the zero-phase Butterworth filter; "fft", the
	seed paper's cleaning of each whole gap-free run (its spectrum times the
	Butterworth amplitude response; see *mocap-clean*(1) *--method*). "fft" needs the
	whole recording, so only *mocap-clean* takes it: *mocapd* refuses it at start, on
	SIGHUP and with *--check-config*, with one line naming the file.

*classes.*_NAME_*.cutoff_hz* (number > 0)
	Cut-off fc of the class (the region 1/2 edge), Hz.

*classes.*_NAME_*.strength_deg* (number >= 0)
	Region-2 noise strength of the class in degrees (for avatar noise,
	*mocap-enliven*).

*classes.*_NAME_*.match* (array of at most 32 strings of 1 to 63 bytes)
	Replaces the class's name patterns: *fnmatch*(3) patterns, case-insensitive (*\**
	any run, *?* one character, *[...]* a set, *[!...]* its complement).

Names of existing classes are case-insensitive, and only the keys given change. A new
name adds a class just before *other*, in file order, starting from the cut-off and
strength of *other*; give it *match* patterns or assign markers to it. Classes are
tried in table order, so a new class only catches names no default class matches. At
most 32 classes; class names have 1 to 31 bytes. The default classes, in order:

[[ *class*
:[ *cutoff_hz*
:[ *strength_deg*
:< *typical names*
|  hand
:  4
:  0.00239
:  RightHandIndex1, LeftHandThumb2, RFIN
|  wrist
:  2
:  0.00239
:  LeftHand, hand_l, RWRA
|  elbow
:  2
:  0.00239
:  LeftForeArm, LELB
|  shoulder
:  1
:  0.00239
:  LeftShoulder, LeftArm, RSHO
|  neck
:  1
:  0.00239
:  Neck, Head, LFHD
|  upper_spine
:  0.5
:  0.00478
:  Spine1, Spine2, Chest, CLAV, C7
|  waist
:  0.5
:  0.00478
:  Spine, LowerBack
|  hips
:  0.25
:  0.00637
:  Hips, Pelvis, LASI, SACR
|  other
:  2
:  0.00239
:  everything else (one unknown_class event per marker)

The full pattern table is in *PROTOCOL.md* ("Joint classes") and in the shipped
_mocapd.json_.

*markers.*_NAME_*.class* (string)
	Class of the marker with exactly this name; the class must exist (a default one
	or one defined under *classes*).

*markers.*_NAME_*.cutoff_hz* (number > 0)
	Cut-off of this marker, overriding its class's.

*classes* is applied before *markers* whatever their order in the file. Precedence for
a marker's class: *markers.*_NAME_*.class*, then the ingest stream message's
*classes*, then pattern matching, then *other*.

# SPECTRA AND BANDS

*noise_floor_hz* (number > 0; default 12)
	The region 2/3 edge, Hz: above it is recording noise.

*sdft.window_s* (number > 0; default 4.0)
	Sliding-DFT window length in seconds (N = round(window_s x rate) samples).

*sdft.window* ("hann" or "rect"; default "hann")
	Window function.

*sdft.bands_every_s* (number > 0; default 0.1)
	Period of the *bands* messages (and of *spectrum* messages), seconds.

*sdft.probes_hz* (array of at most 16 numbers > 0; default [5.0])
	Probe frequencies: the amplitude at the nearest bin is published in *bands*.

# SETTLED TIER, GAPS, OUTPUT

*settled.settle* (number > 0; default 8)
	Latency of the zero-phase tier in group delays: L = max(ceil(settle x tau_max x
	rate), 40) frames.

*settled.two_pass_correct* (boolean; default false)
	Two passes square the amplitude response: the zero-phase tier is -6 dB at the
	cut-off fc and its -3 dB point (*settled_cutoff_hz* of the *stream* message) lies
	below. When true, its filter is designed at Winter's pre-warped fc' =
	(rate/pi) atan(tan(pi fc/rate) / C), C = (sqrt(2) - 1)^(1/(2 order)), so that
	its -3 dB point is fc. The live tier always uses fc.

*gaps.max_gap_s* (number >= 0; default 0.25)
	Longest gap filled by linear interpolation; a longer one publishes null and
	restarts the marker from steady state when it returns.

*spikes* (object; default absent = off)
	Hampel spike removal on the raw input before gap filling and filtering: a sample is
	replaced by the median of the measured samples within k frames when it lies more than
	max(t x 1.4826 x MAD, min_mm) from it. Present = on. Adds k frames of latency to every
	tier (the stream message's *spike_frames*); replaced samples are flagged like
	gap-filled ones and counted in *stats* (*spikes*). See PROTOCOL.md, "Spike removal".

*spikes.enabled* (boolean; default true when *spikes* is given)
	False keeps the stage off.

*spikes.k* (integer 1 to 64; default 3)
	Half window in frames.

*spikes.t* (number > 0; default 3)
	Threshold in robust standard deviations.

*spikes.min_mm* (number >= 0; default 5)
	Threshold floor in mm.

*output.raw* (boolean; default true)
	Include *raw*, *raw_speed* and *raw_accel* (the input and its derivatives) in live
	frames.

# LIMITS

*limits.max_message_bytes* (integer 1 to 2^30; default 1048576)
	Larger ingest messages are rejected.

*limits.max_streams* (integer 1 to 65536; default 64)
	Concurrent streams.

*limits.max_markers* (integer 1 to 2^20; default 1024)
	Markers per stream.

*limits.max_marker_rate* (number > 0; default 2000000)
	Markers times rate (Hz), summed over the open streams: a stream message that would
	go beyond it is rejected. Engine memory and CPU grow with it (about 41 kB per
	marker at 120 Hz with the default window).

*limits.publish_hwm* (integer 1 to 2^24; default 100000)
	Messages queued in the daemon per subscriber; what does not fit is dropped for
	that subscriber (its "n" counters show the gap). Bounds the daemon's memory under
	subscribers that stop reading to subscribers x publish_hwm x (largest published
	message + 64 bytes). The stats message's "subscribers" names the stalled ones.

# SECURITY

Without *security* every endpoint must be local: *ipc://*, *inproc://*, or *tcp://* with
host 127.x.y.z, [::1] or localhost. Otherwise *mocapd* exits 1 with one line naming the
endpoint, e.g. "ingest endpoint tcp://0.0.0.0:5570 is not loopback or ipc: refusing to run
it without "security" (CURVE keys) in the config, or "insecure": true". The host \*, 0.0.0.0, a LAN
address or an interface name are not local. Key files and roles are described in
PROTOCOL.md ("Security"); *mocap-ctl keygen* _OUT_ writes a key pair.

*security* (object; default absent: off)
	CURVE (encryption and authentication) on the ingest, publish and control sockets, a
	ZAP handler in the daemon and roles: *feed* may use ingest, *read* the publish
	socket and the control requests that change nothing (*status*, *streams*, *config*
	get, *profile*, *suggest*), *admin* everything (also *config* set and *reset*). An
	unknown key, a key of the wrong role, a plain client or a wrong server key gets no
	data and no reply; a *read* key's *config* set or *reset* gets an error reply. Each
	refusal is counted in the *stats* message (*refused*, by reason) and logged once per
	peer. Relative paths below resolve against *$CREDENTIALS_DIRECTORY* when it is set
	(the systemd unit's *LoadCredential=*: its keys directory's file server.key is
	mocapd\_server.key there), else against
	the config file's directory. The server key pair is read at start only; the
	*clients* list is reread on *SIGHUP* (see mocapd(8)). Under systemd
	*LoadCredential=* copies the files when the service starts, so a SIGHUP rereads
	that copy: after editing the credential, restart.

*security.server_key* (string; required in *security*)
	The daemon's key pair file: lines "public _KEY_" and "secret _KEY_" (Z85, 40
	characters). Refused when group or others have any permission on it (chmod 600).

*security.clients* (string; required in *security*)
	The allowed clients: a file of lines "_ROLE_ _KEY_ [_comment_]" (_ROLE_ feed, read
	or admin; # starts a comment line), or a directory whose files (in name order, names
	starting with . skipped) are such files. At most 4096 keys, each listed once, lines
	of at most 1024 bytes. Errors name _file_:_line_. Reread on *SIGHUP*: new
	connections use the new list, connections already made keep going.

*security.upstream_key* (string; default none)
	A file with the public key of the *subscribe* upstreams: the daemon connects to them
	as a CURVE client with its own key pair. Required for a non-local upstream.

*insecure* (boolean; default false)
	Allow non-local endpoints without *security*: plaintext, and anyone who can reach
	them may feed, subscribe and change the daemon. For a trusted, isolated network only.

# EXAMPLE

	{"ingest": ["tcp://127.0.0.1:5570", "ipc:///run/mocapd/ingest"],++
 "filter": {"order": 2},++
 "classes": {"wrist": {"cutoff_hz": 2.5}},++
 "markers": {"RWRA": {"class": "wrist"}, "M3": {"cutoff_hz": 3.0}},++
 "idle_timeout_s": 5}

*mocap-ctl config* prints the effective configuration in this layout; that output loads
back unchanged.

# FILES

_SYSCONFDIR/mocapd/mocapd.json_
	The default config installed with mocapd (every key at its default, loopback
	endpoints), used by the systemd unit.

_SYSCONFDIR/mocapd/keys/_
	CURVE key files for the systemd unit (mode 0700, empty when installed): each file
	reaches the service as $CREDENTIALS\_DIRECTORY/mocapd\_FILE, so the config says
	"security": {"server\_key": "mocapd\_server.key", "clients": "mocapd\_clients.keys"}.

# SEE ALSO

*mocapd*(8), *mocap-clean*(1), *mocap-ctl*(1), *fnmatch*(3)
