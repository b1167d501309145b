mocap-synth(1)

# NAME

mocap-synth - write a synthetic motion-capture recording of a signer

# SYNOPSIS

*mocap-synth* [*--rate* _HZ_] [*--duration* _S_] [*--markers* _N_] [*--seed* _N_] [*--gaps*] [*--still*] [*--format* csv|htr] [*--truth* _FILE_] [*-o* _FILE_]

# DESCRIPTION

*mocap-synth* generates a recording whose content is known exactly, for tests, demos
and benchmarks of *mocap-clean*(1) and *mocapd*(8): signing gestures in region 1 (below
each joint class's cut-off), living-body tremor in region 2 (up to 12 Hz) and sensor
noise in region 3. With *--truth* it also writes what was put in regions 2 and 3 per
marker, so the cleaning can be checked against it. The same options and seed give the
same bytes.

The output is a marker CSV (time,<m>\_x,<m>\_y,<m>\_z,..., mm, 17 significant digits,
empty cells for missing samples) or an HTR file (segment origins of the skeleton).

# OPTIONS

*--rate* _HZ_
	Frame rate (default 120).

*--duration* _S_
	Length in seconds (default 60); the recording has round(S x HZ) frames.

*--markers* _N_
	Number of markers (default 20: the upper-body skeleton, Hips to the hands; more
	adds finger joints, then Vicon-style surface markers; fewer keeps the first N).

*--seed* _N_
	Random seed (default 1).

*--gaps*
	Punch occlusion holes: short ones in a few markers (filled by interpolation) and
	one of 1 s (published as null). Not with *--format htr*.

*--still*
	Rest pose: no gestures, only tremor and sensor noise.

*--format* csv|htr
	Output format (default csv).

*--truth* _FILE_
	Write the region-2 and region-3 content per marker as JSON.

*-o*, *--output* _FILE_
	Output file (default standard output).

*--help*, *--version*
	Print the usage or the version and exit.

# EXIT STATUS

0 ok, 1 runtime error, 2 usage error.

# EXAMPLES

	mocap-synth --duration 20 --gaps -o rec.csv++
mocap-feed --fast rec.csv

	mocap-synth --format htr --markers 30 --truth truth.json -o body.htr

# SEE ALSO

*mocap-clean*(1), *mocap-feed*(1), *mocap-convert*(1)
