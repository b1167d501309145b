/* formats/units.h — positions into millimetres with the range check after the scaling it
 * guards. Every path that turns input numbers into mm positions (the file readers, the
 * daemon's ingest decoders) goes through here, so that a value that is finite in its own
 * unit but overflows, or leaves any plausible range, once scaled (1e306 m) is refused with an
 * error instead of turning a filter's state into NaN or inf downstream.
 * Header-only: it runs on the per-sample path.
 */
#ifndef MOCAP_FORMATS_UNITS_H
#define MOCAP_FORMATS_UNITS_H

#include <math.h>
#include <stddef.h>

/* Largest |position| accepted, in mm (10^9 m). Far beyond any capture volume, yet small
 * enough that speeds, squared distances and sliding-DFT sums over it stay finite at any
 * frame rate the daemon accepts. */
#define FMT_MAX_ABS_MM 1e12

/* Scale v[0..n) by scale (mm per unit) in place. NaN (missing) stays NaN. Returns -1 when every
 * scaled value is NaN or within ±FMT_MAX_ABS_MM, else the index of the first value that is
 * not (v[i] then holds the scaled value, possibly inf, for the error message; the caller
 * refuses the whole frame). scale 1 only checks. */
static inline long fmt_units_to_mm(double *v, size_t n, double scale)
{
	long bad = -1;
	for (size_t i = 0; i < n; i++) {
		double x = v[i] * scale;
		v[i] = x;
		/* !(|x| > max) keeps NaN; inf and out-of-range fail */
		if (fabs(x) > FMT_MAX_ABS_MM && bad < 0)
			bad = (long)i;
	}
	return bad;
}

#endif
