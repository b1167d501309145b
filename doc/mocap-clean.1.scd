mocap-clean(1)

# NAME

mocap-clean - clean motion-capture recordings offline with mocapd's engine

# SYNOPSIS

*mocap-clean* *--report* _OUT.html_ _FILE_ [*--config* _FILE_] [*--stream* _NAME_] [*--format* _F_] [*--rate* _HZ_]

*mocap-clean* _FILE_... [*--config* _FILE_] [*--ndjson* | *--csv* | *--elan*] [*--tier* live|settled] [*-o* _OUT_] [*--stream* _NAME_] [*--format* _F_] [*--rate* _HZ_] [*--spectrum* _MARKER_|all]... [*--eaf*] [*--elan-raw*] [*--summary*] [*--quiet*]

# DESCRIPTION

*mocap-clean* reads each _FILE_ (marker CSV, HTR or its GTR variant, BVH, TRC or C3D), runs the engine of
*mocapd*(8) on it, with the same config file, and writes what the daemon would publish.
For the same input and config the output is identical to a recording of the daemon
(*mocap-feed*(1) into *mocapd*, recorded by *mocap-sub*(1)), except the live-only
*stats* messages.

Per marker: Butterworth low-pass filtering at the joint class's cut-off, causal
(*live* tier) and zero-phase (*settled* tier, as scipy's sosfiltfilt), speed and change
of speed by central differences, linear interpolation of short gaps, and the band RMS
of a sliding DFT in three regions (0 to cut-off, cut-off to *noise_floor_hz*, above it).
See *mocapd.conf*(5) for the settings.

Every input is read completely and checked before anything is written to standard
output; files given with *-o* are written under a temporary name and renamed at the end,
so an error never leaves partial output behind. A device or FIFO given with *-o* (such as
_/dev/null_) is written in place instead: it is never replaced by a renamed file.

# OUTPUT

*--ndjson* (default)
	The daemon's messages, one line each: {"topic":"<topic>","msg":{...}} (topics
	*stream.*_S_, *frame.*_S_, *settled.*_S_, *bands.*_S_, *event.*_S_ and, with
	*--spectrum*, *spectrum.*_S_*.*_MARKER_). Numbers have 12 significant digits.

*--csv*
	One row per frame of the tier chosen by *--tier* (default settled): time, then per
	marker _x_, _y_, _z_, _speed_, _accel_ (mm, mm/s, mm/s^2); empty cells where a
	value is missing. With several inputs, *-o* must name an existing directory, which
	receives _NAME.csv_ per input.

*--elan*
	For ELAN: *-o* _DIR_ (an existing directory) receives, per input, _NAME.csv_ (a
	'#' header row, time with fixed decimals, per marker x, y, z, speed and change of
	speed, NaN where missing) and _NAME_tsconf.xml_ (one track per column).

*--report* _OUT.html_
	One self-contained HTML page with the dashboard's panels for the whole file (any
	marker can be chosen in the page; it opens from disk, no server needed).

# OPTIONS

*--config* _FILE_
	The mocapd config file (filters, classes, windows, gaps; see *mocapd.conf*(5)).

*--tier* live|settled
	Tier for *--csv* and *--elan* (default settled).

*-o*, *--output* _OUT_
	Output file (default standard output), or a directory (see above).

*--stream* _NAME_
	Stream name (one input only). Default: the file's base name without its last
	extension, characters other than A-Z a-z 0-9 _ - replaced by _; a name used twice
	gets \_2, \_3, ...

*--format* _F_
	Input format: csv, htr, gtr, bvh, trc, c3d (default: detected; see *mocap-convert*(1)
	for GTR).

*--rate* _HZ_
	Frame rate, overriding the file's.

*--spectrum* _MARKER_|all
	Also write the amplitude spectrum of this marker (repeatable; *all* for every
	marker) with every bands message, as the daemon does for a subscriber of
	*spectrum.*_S_*.*_MARKER_.

*--eaf*
	With *--elan*: also _NAME.eaf_, a minimal ELAN document linking both files.

*--elan-raw*
	With *--elan*: raw speed and change of speed columns beside the clean ones.

*--summary*
	Print on standard error, per joint class, the RMS kept in region 1 and removed in
	regions 2 and 3, and how far the settled positions deviate from the raw input.

*-q*, *--quiet*
	No progress display (shown on a terminal only).

*-h*, *--help*, *-V*, *--version*
	Print the usage or the version and exit.

# ENVIRONMENT

*MOCAP_READ_AHEAD*
	On a machine with more than one CPU, mocap-clean reads the input's frames on a second
	thread, a few blocks ahead (at most 1 MiB of positions), while it cleans the frames
	already read; the output is the same byte for byte. *off* reads them in the one thread.

*MOCAP_SIMD*
	*off* computes BVH's forward kinematics with the scalar code instead of the AVX2 one
	(the same values; for comparisons).

# EXIT STATUS

0 ok, 1 bad input or a runtime error (one line on standard error naming file:line or
the config key), 2 usage error.

# EXAMPLES

	mocap-clean session.htr --summary --csv -o session-clean.csv++
mocap-clean --elan --eaf -o elan/ \*.htr++
mocap-clean take.c3d --config /etc/mocapd/mocapd.json --spectrum RWRA > take.ndjson

# SEE ALSO

*mocapd*(8), *mocapd.conf*(5), *mocap-feed*(1), *mocap-sub*(1), *mocap-convert*(1),
*mocap-synth*(1)
