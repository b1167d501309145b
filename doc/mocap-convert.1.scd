mocap-convert(1)

# NAME

mocap-convert - convert a motion-capture recording to marker CSV, or describe it

# SYNOPSIS

*mocap-convert* _FILE_ *-o* _OUT.csv_|_OUT.ndjson_ [*--format* _F_] [*--rate* _HZ_] [*--units* _U_] [*--stream* _NAME_] [*--dejitter*]

*mocap-convert* _FILE_ *--info* [*--format* _F_] [*--rate* _HZ_] [*--units* _U_] [*--stream* _NAME_]

# DESCRIPTION

*mocap-convert* reads any recording the project's readers understand and writes it as a
marker CSV: a header time,<m>\_x,<m>\_y,<m>\_z,..., then one row per frame, positions in
millimetres with 17 significant digits (so every double survives the round trip
exactly), an empty cell where a sample is missing. The file is processed frame by frame,
so memory does not grow with its length.

Formats:

- *HTR*: marker positions are segment origins by forward kinematics (base position plus
  frame values, all six Euler orders, mm/cm/m, degrees/radians);
- *GTR* (the HTR variant without hierarchy: *FileType GTR* or *DataType GTRS* in the
  header, or *--format gtr*): every segment is a root named by *[BasePosition]*, so its
  marker is base plus frame translation; a *[SegmentNames&Hierarchy]* whose parents are
  all GLOBAL is tolerated. *--info* prints the format as gtr;
- *BVH*: joint positions by forward kinematics, channels in the listed order;
- *TRC*: marker positions as written;
- *C3D*: Intel, DEC and MIPS processor formats, integer or float data, residuals
  (a negative residual marks a missing sample);
- *marker CSV*: as above; the rate is (rows-1)/(t_last-t_first) unless *--rate* is
  given;
- *XDF* (Lab Streaming Layer, as LabRecorder writes it): one motion-capture stream (type
  MoCap, or channel meta-data with PositionX/Y/Z types or x/y/z label suffixes; *--stream*
  picks one of several), clock offsets applied per stream by a least-squares line per
  clock segment (as pyxdf does), frames on the nominal-rate grid with dropped samples as
  missing frames; see the LSL section of PROTOCOL.md.

An output name ending in *.ndjson* gets mocapd's ingest messages instead of CSV: one
stream message, one frame per frame, end; exactly what *mocap-feed --dry-run --fast*
prints for the same file.

With *--info* it prints the format, rate, frame count, markers, units ("not declared,
assumed mm" for a file without a unit), and the gaps of every marker instead; for an XDF
file first every stream with its id, name, type, channel format, channel count, rate,
sample count and clock offsets.

# OPTIONS

*-o*, *--output* _FILE_
	Write the CSV to _FILE_ (*-* for standard output).

*-i*, *--info*
	Print format, rate, frames, markers, units and gaps per marker.

*-f*, *--format* _F_
	Input format: auto (default: detect by content, then by extension), csv, htr, gtr,
	bvh, trc, c3d, xdf. htr also reads a file whose header says GTR; gtr reads an HTR-like
	file as GTR whatever its header says.

*-r*, *--rate* _HZ_
	Override the file's frame rate (times become index / HZ for formats without a time
	column).

*-s*, *--stream* _NAME_
	XDF: the stream to read. With .ndjson output also the ingest stream name (default:
	the file's base name).

*-u*, *--units* mm|cm|m|in
	Unit of a file that declares none (BVH, marker CSV, an XDF stream without <unit>);
	default mm. Files that declare their unit keep it. A skeleton outside 1.2-2.2 m tall
	or markers spread over more than 20 m in the assumed unit give a warning on stderr.

*--dejitter*
	XDF: replace a regular stream's time stamps by their least-squares line per run
	without a break (pyxdf's dejitter). Off by default, so dropped samples stay gaps.


*-h*, *--help*, *-V*, *--version*
	Print the usage or the version and exit.

# ENVIRONMENT

*MOCAP_READ_AHEAD*
	On a machine with more than one CPU, mocap-convert reads the input's frames on a second
	thread, a few blocks ahead (at most 1 MiB of positions), while it writes the frames
	already read; the output is the same byte for byte. *off* reads them in the one thread.

*MOCAP_SIMD*
	*off* computes BVH's forward kinematics with the scalar code instead of the AVX2 one
	(the same values; for comparisons).

# EXIT STATUS

0 ok, 1 runtime error (one line "mocap-convert: FILE:LINE: what"), 2 usage error.

# EXAMPLES

	mocap-convert session.htr -o session.csv++
mocap-convert take.c3d --info

# SEE ALSO

*mocap-clean*(1), *mocap-feed*(1), *mocap-synth*(1)
