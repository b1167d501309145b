mocap-enliven(1)

# NAME

mocap-enliven - region-2 profiles and band-limited Perlin noise for avatars

# SYNOPSIS

*mocap-enliven profile* _FILE_ [*--config* _FILE_] [*--units* mm|cm|m|in] [*-o* _profile.json_]

*mocap-enliven profile* *--endpoint* _EP_ *--stream* _S_ [*--publish-endpoint* _EP_] [*--listen* _S_] [*--server-key* _FILE_ *--key* _FILE_] [*-o* _profile.json_]

*mocap-enliven generate* [*--profile* _P_] [*--skeleton* _FILE_] *--rate* _HZ_ *--duration* _S_ [*--seed* _N_] [*--bandpass* _N_] [*--publish* _EP_ | *-o* _OUT_]

*mocap-enliven apply* _IN.bvh_|_IN.htr_|_IN.gtr_ [*--profile* _P_] *-o* _OUT_ [*--hips-only*] [*--seed* _N_] [*--bandpass* _N_]

# DESCRIPTION

The frequencies between a joint's linguistic cut-off and 12 Hz (region 2) are noise to a
linguist but life to an avatar. *mocap-enliven* measures them and turns them into noise that
runs all the time, signing or at rest.

*profile*
	Per joint class, the region-2 RMS in mm of a recording (any format *mocap-clean*(1)
	reads, through the same engine and *--config*; *--units* gives the unit of a BVH, CSV
	or XDF file that declares none, default mm), and the angle by the small-angle rule
	θ ≈ d / r with r the segment length (the mean distance to the parent marker; guessed
	along the class chain for files without a hierarchy). Live: the region-2 values come
	from *mocapd*(8)'s *profile* control call on _EP_, lever arms from *frame.*_S_ on the
	publish endpoint (default tcp://127.0.0.1:5571) for *--listen* seconds (default 2).
	With the daemon's *security* on, *--server-key* _FILE_ (its public key) and *--key*
	_FILE_ (a *read* key pair) as in *mocap-ctl*(1).
	Writes {"<class>":{"band_hz":[fc,12],"rms_mm":..,"rms_deg":..,"lever_mm":..,
	"markers":..,"seed_deg":..}} to *-o* or stdout, and a table beside the seed's values
	on stderr. Measure from still or slowly moving recordings: large gestures leak into a
	4-s window's region 2.

*generate*
	Rotation offsets in degrees, one NDJSON line per sample,
	{"t":0.0083,"joints":{"wrist":[rx,ry,rz],...}}; keys are the profile's classes, or
	the joint names of *--skeleton* (a BVH or HTR file) mapped to classes. Each key has
	three independent axes of 1-D improved Perlin noise (quintic fade, permutation hash,
	seeded by *--seed* and the key's name), octaves with lattice rates chosen from the
	band, an order-*--bandpass* Butterworth band-pass (default 2, 0 = none), scaled to
	the profile's rms_deg per axis, with a soft limiter at 4 times that RMS. *--publish*
	_EP_ sends the same messages on a ZeroMQ PUB socket, paced in real time.

*apply*
	The same animation with the noise added to the rotation channels of every joint whose
	class is in the profile, for every frame (never switched off while signing); the file
	structure, channel order, units and untouched channels are kept exactly.
	*--hips-only*: one generator, on the hips (the low-cost variant).
	A BVH file is read by the same parser as *mocap-clean*'s, so both tools accept and
	reject the same files: keywords in upper case as written (HIERARCHY, ROOT, JOINT,
	End Site, OFFSET, CHANNELS, MOTION), one OFFSET per joint, at least one frame, one line
	per frame with exactly one value per channel.
	An HTR or GTR file is read by the same grammar as *mocap-clean*'s too (the same
	files accepted, the same errors): NumFrames frames are loaded and rows beyond them
	ignored; the frame-number, SF and BoneLength columns, which the position reader
	ignores, are written back as read (a value that is not a number as nan, an absent SF
	as 1).

Without *--profile* the seed's table is used: 6.37e-3° at the hips, 4.78e-3° waist and
upper spine, 2.39e-3° elsewhere, band [fc, 12 Hz]. A band edge at or above 0.45 times the
rate is lowered to 0.45 times the rate (said once on stderr).

# EXIT STATUS

0 ok, 1 bad input or runtime error, 2 usage error.

# SEE ALSO

*mocapd*(8), *mocap-clean*(1), *mocap-synth*(1)
