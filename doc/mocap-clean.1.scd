mocap-clean(1)

# NAME

mocap-clean - clean motion-capture recordings offline with mocapd's engine

# SYNOPSIS

*mocap-clean* *--report* _OUT.html_ _FILE_ [*--config* _FILE_] [*--stream* _NAME_] [*--format* _F_] [*--rate* _HZ_]

*mocap-clean* *--suggest-cutoffs* _FILE_... [*--config* _FILE_] [*--config-out* _FILE_] [*--ndjson*]

*mocap-clean* _FILE_... [*--config* _FILE_] [*--ndjson* | *--csv* | *--elan*] [*--tier* live|settled] [*-o* _OUT_] [*--stream* _NAME_] [*--format* _F_] [*--rate* _HZ_] [*--spectrum* _MARKER_|all]... [*--eaf*] [*--elan-raw*] [*--summary*] [*--quiet*] [*--method* iir|fft] [*--to* c3d|trc|csv] [*--speed*] [*--units* _U_] [*--dejitter*]

*mocap-clean* _DIR_OR_FILE_... *-o* _OUTDIR_ [*--jobs* _N_] [*--force*] [*--manifest* _FILE_] [*--shard* _K_/_N_] [*--ndjson* | *--csv* | *--to* c3d|trc] [*--config* _FILE_] [reading and cleaning options]

*mocap-clean* *--merge-summaries* _OUTDIR_OR_CSV_... [*-o* _OUT.csv_]

# DESCRIPTION

*mocap-clean* reads each _FILE_ (marker CSV, HTR or its GTR variant, BVH, TRC, C3D or XDF), runs the engine of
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
	value is missing. With several inputs, *-o* names a directory (made, with its
	missing parents, as *mkdir -p* would), which receives _NAME.csv_ per input.

*--elan*
	For ELAN: *-o* _DIR_ (made, with its missing parents, as *mkdir -p* would; a
	file in the way is an error, exit 1) receives, per input, _NAME.csv_ (a
	'#' header row, time with fixed decimals, per marker x, y, z, speed and change of
	speed, NaN where missing) and _NAME_tsconf.xml_ (one track per column).

*--report* _OUT.html_
	One self-contained HTML page with the dashboard's panels for the whole file (any
	marker can be chosen in the page; it opens from disk, no server needed).

# A CORPUS AT ONCE

A directory among the inputs, or any of *--jobs*, *--force*, *--manifest* and *--shard*,
makes a corpus run: *-o* names a directory (made as *mkdir -p* would) and every
recording is cleaned into its own file there.

*Which files.* A directory is walked (its subdirectories too; entries whose names start
with "." and symbolic links to directories are not followed, nor _OUTDIR_ when it lies
inside). A file in it is a recording when the readers recognise it: by its content (the
first 512 bytes: C3D's parameter key, "XDF:", an HTR "[" section, BVH's HIERARCHY, TRC's
PathFileType, a CSV "time," header), else by its extension, as the default *--format* (detect) does;
other files are ignored. A file named on the command line or in a manifest is always cleaned
(and fails when it is no recording).

*Where outputs go.* At the input's path relative to its directory argument (a file
argument: its base name; a relative manifest entry: its path as written, "./" dropped,
".." refused; an absolute one: its whole path without the leading "/"), with the last
extension replaced by the output's: _.ndjson_ (default), _.csv_ (*--csv*), _.c3d_ or
_.trc_ (*--to*). Two inputs that would give one output are refused before anything runs
(exit 1). Each output is byte for byte what *mocap-clean* _INPUT_ *-o* _OUTPUT_ with the
same options writes (the stream name is the file's, as there).

*Resuming.* An output whose modification time is later than its input's and the
*--config* file's is up to date and skipped (*--force* redoes it). Options are not
compared: after changing one, use *--force* or a new _OUTDIR_. Each output is written
to _OUTPUT.tmp.PID_ and renamed when complete, and the temporary file of a worker that
ends without finishing is removed, so no partial output survives an error, a crash of a
worker or an interruption.

*Parallel.* *--jobs* _N_ files are cleaned at a time, each in a child process (fork);
the one-file path is not thread-safe (FFTW's planner, a static output buffer), and a
process per file confines a failure to that file. SIGINT or SIGTERM (Ctrl-C) stops the
run: the running files are abandoned (their temporaries removed), the summary lists the
files that finished, and a new run resumes.

*Progress.* On a terminal (unless *-q*), one line for the corpus: a bar by input
bytes, files done of all and running, frames cleaned, frames per second and the
estimated time left (from the bytes cleaned so far). Nothing when standard error is no
terminal. The messages of each file (warnings, errors) are printed as it ends.

*Summary.* _OUTDIR/mocap-clean-summary.csv_ (with *--shard* _K_/_N_:
_mocap-clean-summary.shard-K-of-N.csv_), written at the end (also when interrupted),
one row per file of the run sorted by output path, columns *input*, *output* (relative to
_OUTDIR_), *frames* (read), *markers*, *gaps_filled* (short gaps interpolated, the
"filled" events), *seconds* (wall time of the file), *status* (*ok*, *skipped*: up to
date, with the previous summary's numbers, or *failed*) and *error* (the reason, one
line, naming the file). Each run rewrites it with its own files (keep one output
format per _OUTDIR_). When a file failed, the run lists them on standard error and
exits 1.

*Shards (Slurm).* *--shard* _K_/_N_ cleans only shard _K_ (0 <= _K_ < _N_) of the
file list: the list (walked, or from *--manifest*) sorted by output path in byte order,
file _i_ (from 0) belonging to shard _i_ mod _N_. The same inputs give the same shards
on every node, and _N_ shard runs together clean every file once.
_tools/slurm/mocap-clean.sbatch_ runs them as a job array (*sbatch --array=0-*(_N_-1)) and
merges the summaries in a job that runs after all tasks (*--dependency=afterany*).

# OPTIONS

*--config* _FILE_
	The mocapd config file (filters, classes, windows, gaps; see *mocapd.conf*(5)).

*--tier* live|settled
	Tier for *--csv*, *--elan*, C3D and TRC (default settled).

*--to* c3d|trc|csv
	Write the tier as a marker file (one input). Chosen by the extension as well:
	*-o* _OUT.c3d_ or *-o* _OUT.trc_. C3D: float, Intel, POINT and TRIAL parameters, the
	residual word 0 for a measured sample, 1 (camera mask 0) for a gap-filled one, -1 for
	a missing one; when the input is a C3D file its other parameter groups, its analog
	samples (same values; integer ones as the same integers in float) and its header
	events pass through. TRC: OpenSim's layout, the input's units, 6 decimals of a mm,
	empty cells for missing samples. csv is *--csv*.

*--speed*
	With C3D output: one more point _MARKER_\_speed per marker, X = speed (mm/s), Y =
	change of speed (mm/s^2), Z = 0, listed in POINT:SCALARS and described in
	MOCAPD:SPEED_LAYOUT. TRC has no room for it (a usage error); CSV and ELAN always
	have speed.

*--units* mm|cm|m|in
	Unit of a file that declares none (BVH, marker CSV, an XDF stream without <unit>);
	default mm. Files that declare their unit keep it. A skeleton outside 1.2-2.2 m tall
	or markers spread over more than 20 m in the assumed unit give a warning on stderr.

*--dejitter*
	XDF: replace a regular stream's time stamps by their least-squares line per run
	without a break (pyxdf's dejitter). Off by default, so dropped samples stay gaps.



*--method* iir|fft
	How the settled tier cleans, overriding the config's *filter.method*. *iir*
	(default): zero-phase Butterworth (the filter forward, then backward). *fft*: the
	seed paper's cleaning, a Butterworth filter based on a Fourier transform, per
	gap-free run x[0..n-1] of each marker axis (a gap longer than *gaps.max_gap_s*
	ends a run):
	d = x - the line through x[0] and x[n-1]; e = [d, -d[n-2..1]] (period 2n-2);
	y = irfft(rfft(e) · 1/sqrt(1 + (f/fc)^(2·order)))[0..n-1] + that line, with
	f = k·fs/(2n-2) per bin, fc the marker's cut-off and order *filter.order*. The
	settled tier (NDJSON, *--csv*, *--elan*, *--report*) then carries y, with speed
	and change of speed computed from it; the live tier stays the causal filter. The
	whole run is kept in memory and the settled frames come out when it ends. *mocapd*
	refuses *fft* (it needs the whole recording).

*-o*, *--output* _OUT_
	Output file (default standard output), or a directory (see above).

*--stream* _NAME_
	Stream name (one input only). Default: the file's base name without its last
	extension, characters other than A-Z a-z 0-9 _ - replaced by _; a name used twice
	gets \_2, \_3, ... For an XDF file also the LSL stream to read when it has several.

*--format* _F_
	Input format: csv, htr, gtr, bvh, trc, c3d, xdf (default: detected; see *mocap-convert*(1)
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
	regions 2 and 3, the settled tier's -3 dB frequency (*settled_cutoff_hz*), and how
	far the settled positions deviate from the raw input (*max |dev|*, mm, and the share
	of samples within 1 mm: the seed paper's "over 99 % of samples deviate by less than a
	millimetre"), for either *--method*.

*--suggest-cutoffs*
	Do not clean: run Winter's residual analysis on every input and print, per marker and
	per joint class, the current cut-off, the suggested one (Hz; "short" without a gap-free
	run of 2 s, "noise" when the residual never rises above the noise line), the noise RMS
	(mm, the intercept of the line fitted to the residual from 12 Hz, or fs/4 when lower, to
	0.45 fs) and the share of power below the suggestion. A marker takes its highest axis, a
	class the median of its markers. With *--ndjson*, one JSON object per input instead (the
	layout of *mocap-ctl suggest*). Uses every CPU (*MOCAP_THREADS* sets the count). The
	exact definition is in PROTOCOL.md, "Residual analysis".

*--config-out* _FILE_
	With *--suggest-cutoffs*: write the config (the *--config* file, or the defaults) with
	each class's cut-off set to its suggested median over all inputs and each marker that
	has a suggestion given its own; *mocap-clean* and *mocapd* load it as is.

*--jobs* _N_
	Corpus run: clean _N_ files at a time (1 to 1024; default: the CPUs this process
	may run on, as *nproc* counts them).

*--force*
	Corpus run: clean files whose output is up to date too.

*--manifest* _FILE_
	Corpus run: the inputs, one path a line (relative to the current directory; blank
	lines and lines starting with "#" ignored; a directory is walked), besides any given
	as arguments.

*--shard* _K_/_N_
	Corpus run: shard _K_ of _N_ only (see *A CORPUS AT ONCE*).

*--merge-summaries*
	Read the summaries of the _OUTDIR_s (their _mocap-clean-summary.shard-K-of-N.csv_
	files, or their _mocap-clean-summary.csv_ when they have none) or CSV files given, and
	write one, sorted by output path, to *-o* _OUT.csv_ (default standard output). A
	shard of _N_ that is missing is named; the failed files are listed. Exit 1 when a
	shard is missing, a summary cannot be read or a file failed.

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
	mocap-clean --suggest-cutoffs session.htr --config-out suggested.json++
mocap-clean --elan --eaf -o elan/ \*.htr++
mocap-clean take.c3d --config /etc/mocapd/mocapd.json --spectrum RWRA > take.ndjson++
mocap-clean corpus/ -o clean/ --csv --config lab.json++
mocap-clean --manifest trials.txt -o clean/ --shard 3/8 -q++
mocap-clean --merge-summaries clean/ -o clean/mocap-clean-summary.csv++
sbatch --array=0-7 tools/slurm/mocap-clean.sbatch clean/ corpus/ --csv

# SEE ALSO

*mocapd*(8), *mocapd.conf*(5), *mocap-feed*(1), *mocap-sub*(1), *mocap-convert*(1),
*mocap-synth*(1)
