/* client/synth/synth_skel.c — skeleton tables, gestures and forward kinematics of mocap-synth.
 *
 * The marker list is a static table (parents first); right-side entries are the mirror images of
 * the left ones (x negated, Euler y and z negated: M*R(x,y,z)*M = R(x,-y,-z) for M = diag(-1,1,1)).
 * PRNG: splitmix64 (Steele et al. 2014) to seed xoshiro256** (Blackman & Vigna 2018).
 */
#include "client/synth/synth_skel.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- PRNG ---------------------------------------------------------------------------------- */

static uint64_t splitmix64(uint64_t *x)
{
	uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
	return z ^ (z >> 31);
}

void synth_rng_seed(synth_rng *r, uint64_t seed, uint64_t stream)
{
	uint64_t x = seed ^ (stream * 0xd1342543de82ef95ULL + 0x2545f4914f6cdd1dULL);
	for (int i = 0; i < 4; i++)
		r->s[i] = splitmix64(&x);
}

static inline uint64_t rotl(uint64_t x, int k)
{
	return (x << k) | (x >> (64 - k));
}

uint64_t synth_rng_next(synth_rng *r)
{
	uint64_t *s = r->s;
	uint64_t out = rotl(s[1] * 5, 7) * 9;
	uint64_t t = s[1] << 17;
	s[2] ^= s[0];
	s[3] ^= s[1];
	s[1] ^= s[2];
	s[0] ^= s[3];
	s[2] ^= t;
	s[3] = rotl(s[3], 45);
	return out;
}

double synth_rng_uniform(synth_rng *r, double lo, double hi)
{
	double u = (double)(synth_rng_next(r) >> 11) * 0x1.0p-53;
	return lo + (hi - lo) * u;
}

/* ---- tables -------------------------------------------------------------------------------- */

typedef struct class_row {
	const char *name;
	double cutoff_hz;
	double strength_deg;
} class_row;

/* DESIGN.md section 1. */
static const class_row CLASSES[] = {
	{ "hips", 0.25, 6.37e-3 },     { "waist", 0.5, 4.78e-3 },  { "upper_spine", 0.5, 4.78e-3 },
	{ "neck", 1.0, 2.39e-3 },      { "shoulder", 1.0, 2.39e-3 }, { "elbow", 2.0, 2.39e-3 },
	{ "wrist", 2.0, 2.39e-3 },     { "hand", 4.0, 2.39e-3 },   { "other", 2.0, 2.39e-3 },
};

typedef struct row {
	const char *name;       /* left-side or centre name; "Left" is replaced for the mirror */
	const char *parent;     /* NULL = root */
	int is_joint;
	double off[3];          /* mm */
	double rest[3];         /* deg */
	const char *cls;
	double amp[3];          /* gesture amplitude (deg) per Euler axis */
	int mirror;             /* 1: emit the left entry then its right mirror; 0: centre only */
} row;

/* Default upper body: 20 markers (the centre 6 + 7 per side). */
static const row BODY[] = {
	{ "Hips", NULL, 1, { 0, 1000, 0 }, { 0, 0, 0 }, "hips", { 1.5, 3, 1.5 }, 0 },
	{ "Spine", "Hips", 1, { 0, 100, 0 }, { 0, 0, 0 }, "waist", { 2, 2, 2 }, 0 },
	{ "Spine1", "Spine", 1, { 0, 120, 0 }, { 0, 0, 0 }, "upper_spine", { 1.5, 1.5, 1.5 }, 0 },
	{ "Spine2", "Spine1", 1, { 0, 120, 0 }, { 0, 0, 0 }, "upper_spine", { 1.5, 1.5, 1.5 }, 0 },
	{ "Neck", "Spine2", 1, { 0, 160, 10 }, { 0, 0, 0 }, "neck", { 4, 6, 3 }, 0 },
	{ "Head", "Neck", 1, { 0, 100, 15 }, { 0, 0, 0 }, "neck", { 6, 8, 4 }, 0 },
};
static const row ARM[] = {
	{ "LeftShoulder", "Spine2", 1, { 35, 120, 0 }, { 0, 0, 0 }, "shoulder", { 4, 8, 8 }, 1 },
	{ "LeftArm", "LeftShoulder", 1, { 140, 0, 0 }, { 0, 10, -70 }, "shoulder", { 35, 45, 40 }, 1 },
	{ "LeftForeArm", "LeftArm", 1, { 285, 0, 0 }, { 0, -85, 0 }, "elbow", { 15, 45, 12 }, 1 },
	{ "LeftHand", "LeftForeArm", 1, { 255, 0, 0 }, { 0, 0, 0 }, "wrist", { 25, 15, 25 }, 1 },
	{ "LeftHandIndex1", "LeftHand", 1, { 95, 0, 25 }, { 0, 0, 0 }, "hand", { 5, 5, 20 }, 1 },
	{ "LeftHandThumb1", "LeftHand", 1, { 30, -15, 35 }, { 0, 0, 0 }, "hand", { 5, 10, 10 }, 1 },
	{ "LeftHandMiddle1", "LeftHand", 1, { 95, 0, 5 }, { 0, 0, 0 }, "hand", { 5, 5, 20 }, 1 },
};
/* More finger joints (hand class), per side. */
static const row FINGERS[] = {
	{ "LeftHandIndex2", "LeftHandIndex1", 1, { 40, 0, 0 }, { 0, 0, 0 }, "hand", { 3, 3, 20 }, 1 },
	{ "LeftHandIndex3", "LeftHandIndex2", 1, { 25, 0, 0 }, { 0, 0, 0 }, "hand", { 3, 3, 15 }, 1 },
	{ "LeftHandMiddle2", "LeftHandMiddle1", 1, { 45, 0, 0 }, { 0, 0, 0 }, "hand", { 3, 3, 20 }, 1 },
	{ "LeftHandMiddle3", "LeftHandMiddle2", 1, { 28, 0, 0 }, { 0, 0, 0 }, "hand", { 3, 3, 15 }, 1 },
	{ "LeftHandThumb2", "LeftHandThumb1", 1, { 32, 0, 12 }, { 0, 0, 0 }, "hand", { 3, 8, 8 }, 1 },
	{ "LeftHandThumb3", "LeftHandThumb2", 1, { 26, 0, 8 }, { 0, 0, 0 }, "hand", { 3, 8, 8 }, 1 },
	{ "LeftHandRing1", "LeftHand", 1, { 88, 0, -15 }, { 0, 0, 0 }, "hand", { 5, 5, 20 }, 1 },
	{ "LeftHandRing2", "LeftHandRing1", 1, { 42, 0, 0 }, { 0, 0, 0 }, "hand", { 3, 3, 20 }, 1 },
	{ "LeftHandRing3", "LeftHandRing2", 1, { 26, 0, 0 }, { 0, 0, 0 }, "hand", { 3, 3, 15 }, 1 },
	{ "LeftHandPinky1", "LeftHand", 1, { 78, 0, -33 }, { 0, 0, 0 }, "hand", { 5, 5, 20 }, 1 },
	{ "LeftHandPinky2", "LeftHandPinky1", 1, { 32, 0, 0 }, { 0, 0, 0 }, "hand", { 3, 3, 20 }, 1 },
	{ "LeftHandPinky3", "LeftHandPinky2", 1, { 22, 0, 0 }, { 0, 0, 0 }, "hand", { 3, 3, 15 }, 1 },
};
/* Vicon-style surface markers (offsets in the frame of the joint they ride on). Names are given
 * for both sides explicitly (no mirroring) so the order can interleave them. */
static const row SURFACE[] = {
	{ "RWRA", "RightHand", 0, { 5, 0, 28 }, { 0 }, "wrist", { 0 }, 0 },
	{ "RWRB", "RightHand", 0, { 5, 0, -28 }, { 0 }, "wrist", { 0 }, 0 },
	{ "LWRA", "LeftHand", 0, { 5, 0, 28 }, { 0 }, "wrist", { 0 }, 0 },
	{ "LWRB", "LeftHand", 0, { 5, 0, -28 }, { 0 }, "wrist", { 0 }, 0 },
	{ "RELB", "RightForeArm", 0, { 0, 30, 0 }, { 0 }, "elbow", { 0 }, 0 },
	{ "LELB", "LeftForeArm", 0, { 0, 30, 0 }, { 0 }, "elbow", { 0 }, 0 },
	{ "RSHO", "RightArm", 0, { 0, 40, 0 }, { 0 }, "shoulder", { 0 }, 0 },
	{ "LSHO", "LeftArm", 0, { 0, 40, 0 }, { 0 }, "shoulder", { 0 }, 0 },
	{ "RFIN", "RightHand", 0, { -70, 15, 0 }, { 0 }, "hand", { 0 }, 0 },
	{ "LFIN", "LeftHand", 0, { 70, 15, 0 }, { 0 }, "hand", { 0 }, 0 },
	{ "C7", "Spine2", 0, { 0, 150, -70 }, { 0 }, "upper_spine", { 0 }, 0 },
	{ "CLAV", "Spine2", 0, { 0, 140, 70 }, { 0 }, "upper_spine", { 0 }, 0 },
	{ "STRN", "Spine2", 0, { 0, 60, 90 }, { 0 }, "upper_spine", { 0 }, 0 },
	{ "T10", "Spine1", 0, { 0, 40, -90 }, { 0 }, "upper_spine", { 0 }, 0 },
	{ "RFHD", "Head", 0, { -50, 80, 80 }, { 0 }, "neck", { 0 }, 0 },
	{ "LFHD", "Head", 0, { 50, 80, 80 }, { 0 }, "neck", { 0 }, 0 },
	{ "RBHD", "Head", 0, { -50, 80, -70 }, { 0 }, "neck", { 0 }, 0 },
	{ "LBHD", "Head", 0, { 50, 80, -70 }, { 0 }, "neck", { 0 }, 0 },
	{ "RUPA", "RightArm", 0, { -140, 0, -45 }, { 0 }, "shoulder", { 0 }, 0 },
	{ "LUPA", "LeftArm", 0, { 140, 0, -45 }, { 0 }, "shoulder", { 0 }, 0 },
	{ "RFRM", "RightForeArm", 0, { -130, 30, 0 }, { 0 }, "elbow", { 0 }, 0 },
	{ "LFRM", "LeftForeArm", 0, { 130, 30, 0 }, { 0 }, "elbow", { 0 }, 0 },
	{ "RASI", "Hips", 0, { -120, 0, 80 }, { 0 }, "hips", { 0 }, 0 },
	{ "LASI", "Hips", 0, { 120, 0, 80 }, { 0 }, "hips", { 0 }, 0 },
	{ "RPSI", "Hips", 0, { -50, 30, -100 }, { 0 }, "hips", { 0 }, 0 },
	{ "LPSI", "Hips", 0, { 50, 30, -100 }, { 0 }, "hips", { 0 }, 0 },
};
/* Numbered extras beyond the named list: "<base>_<k>" riding on joint, in this rotation. */
static const struct extra {
	const char *base;
	const char *joint;
	const char *cls;
	double sx;              /* x sign of the offset (side) */
} EXTRAS[] = {
	{ "RightWrist", "RightHand", "wrist", -1 },    { "LeftWrist", "LeftHand", "wrist", 1 },
	{ "RightForeArm", "RightForeArm", "elbow", -1 }, { "LeftForeArm", "LeftForeArm", "elbow", 1 },
	{ "RightUpperArm", "RightArm", "shoulder", -1 }, { "LeftUpperArm", "LeftArm", "shoulder", 1 },
	{ "Head", "Head", "neck", 1 },                 { "Chest", "Spine2", "upper_spine", 1 },
};

#define N_BODY (sizeof BODY / sizeof BODY[0])
#define N_ARM (sizeof ARM / sizeof ARM[0])
#define N_FINGERS (sizeof FINGERS / sizeof FINGERS[0])
#define N_SURFACE (sizeof SURFACE / sizeof SURFACE[0])
#define N_EXTRAS (sizeof EXTRAS / sizeof EXTRAS[0])

size_t synth_skel_default_count(void)
{
	return N_BODY + 2 * N_ARM;
}

static const class_row *class_of(const char *name)
{
	for (size_t i = 0; i < sizeof CLASSES / sizeof CLASSES[0]; i++)
		if (strcmp(CLASSES[i].name, name) == 0)
			return &CLASSES[i];
	return &CLASSES[sizeof CLASSES / sizeof CLASSES[0] - 1];
}

static int find(const synth_skel *s, const char *name)
{
	for (size_t i = 0; i < s->n; i++)
		if (strcmp(s->m[i].name, name) == 0)
			return (int)i;
	return -1;
}

static double norm3(const double v[3])
{
	return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* Append one marker from a row (mirrored to the right side when right != 0). Stops silently at
 * the requested count; the caller checks s->n. */
static void add_row(synth_skel *s, size_t cap, const row *r, int right)
{
	if (s->n >= cap)
		return;
	synth_marker *m = &s->m[s->n];
	memset(m, 0, sizeof *m);
	const char *nm = r->name, *pa = r->parent;
	char pbuf[SYNTH_NAME_MAX];
	if (right) {
		/* "LeftXxx" -> "RightXxx" (all mirrored rows start with "Left"). */
		snprintf(m->name, sizeof m->name, "Right%s", nm + 4);
		if (pa && strncmp(pa, "Left", 4) == 0) {
			snprintf(pbuf, sizeof pbuf, "Right%s", pa + 4);
			pa = pbuf;
		}
	} else {
		snprintf(m->name, sizeof m->name, "%s", nm);
	}
	m->parent = pa ? find(s, pa) : -1;
	m->is_joint = r->is_joint;
	for (int a = 0; a < 3; a++) {
		m->offset[a] = r->off[a];
		m->rest[a] = r->rest[a];
		m->gest_amp[a] = r->amp[a];
	}
	if (right) {
		m->offset[0] = -m->offset[0];
		m->rest[1] = -m->rest[1];
		m->rest[2] = -m->rest[2];
	}
	const class_row *c = class_of(r->cls);
	m->cls = c->name;
	m->cutoff_hz = c->cutoff_hz;
	m->strength_deg = c->strength_deg;
	m->side = r->mirror ? (right ? 2 : 1) : 0;
	s->n++;
}

static void add_extra(synth_skel *s, size_t k, synth_rng *r)
{
	const struct extra *e = &EXTRAS[k % N_EXTRAS];
	synth_marker *m = &s->m[s->n];
	memset(m, 0, sizeof *m);
	snprintf(m->name, sizeof m->name, "%s_%zu", e->base, k / N_EXTRAS + 1);
	m->parent = find(s, e->joint);
	m->is_joint = 0;
	/* A point 30..60 mm from the joint, on its side of the body. */
	double d = synth_rng_uniform(r, 30, 60);
	double az = synth_rng_uniform(r, 0, 2 * M_PI), el = synth_rng_uniform(r, -0.8, 0.8);
	m->offset[0] = e->sx * fabs(d * cos(el) * cos(az));
	m->offset[1] = d * sin(el);
	m->offset[2] = d * cos(el) * sin(az);
	const class_row *c = class_of(e->cls);
	m->cls = c->name;
	m->cutoff_hz = c->cutoff_hz;
	m->strength_deg = c->strength_deg;
	s->n++;
}

/* Gesture terms of marker i: frequencies in [0.2, 1] * fc/4 so that the FK harmonics of the
 * angles stay below the cut-offs of the markers they move; weights normalised to sum 1. */
static void draw_gesture(synth_marker *m, uint64_t seed, size_t i)
{
	synth_rng r;
	synth_rng_seed(&r, seed, 1000 + i);
	double fmax = m->cutoff_hz / 4.0;
	for (int a = 0; a < 3; a++) {
		double ws = 0;
		for (int k = 0; k < SYNTH_GEST_TERMS; k++) {
			m->gest_f[a][k] = synth_rng_uniform(&r, 0.2 * fmax, fmax);
			m->gest_w[a][k] = synth_rng_uniform(&r, 0.5, 1.0);
			m->gest_ph[a][k] = synth_rng_uniform(&r, 0, 2 * M_PI);
			ws += m->gest_w[a][k];
		}
		for (int k = 0; k < SYNTH_GEST_TERMS; k++)
			m->gest_w[a][k] /= ws;
	}
	/* The right hand is the dominant one while signing. */
	if (m->side == 1)
		for (int a = 0; a < 3; a++)
			m->gest_amp[a] *= 0.6;
}

synth_skel *synth_skel_create(size_t n, uint64_t seed)
{
	if (n == 0)
		n = synth_skel_default_count();
	if (n > SYNTH_MAX_MARKERS)
		return NULL;
	synth_skel *s = calloc(1, sizeof *s);
	if (!s)
		return NULL;
	s->m = calloc(n, sizeof *s->m);
	if (!s->m) {
		free(s);
		return NULL;
	}
	for (size_t i = 0; i < N_BODY; i++)
		add_row(s, n, &BODY[i], 0);
	for (int side = 0; side < 2; side++)
		for (size_t i = 0; i < N_ARM; i++)
			add_row(s, n, &ARM[i], side);
	for (int side = 0; side < 2; side++)
		for (size_t i = 0; i < N_FINGERS; i++)
			add_row(s, n, &FINGERS[i], side);
	for (size_t i = 0; i < N_SURFACE; i++)
		add_row(s, n, &SURFACE[i], 0);
	synth_rng xr;
	synth_rng_seed(&xr, seed, 999);
	for (size_t k = 0; s->n < n; k++)
		add_extra(s, k, &xr);

	for (size_t i = 0; i < s->n; i++) {
		synth_marker *m = &s->m[i];
		if (m->is_joint)
			s->n_joints++;
		if (m->parent < 0) {
			m->segment_mm = 100.0; /* the pelvis: a lever of ~ half the hip width */
		} else if (m->is_joint) {
			m->segment_mm = norm3(m->offset);
		} else {
			const synth_marker *j = &s->m[m->parent];
			double v[3] = { m->offset[0], m->offset[1], m->offset[2] };
			if (j->parent >= 0)
				for (int a = 0; a < 3; a++)
					v[a] += j->offset[a];
			m->segment_mm = norm3(v);
		}
		if (m->is_joint)
			draw_gesture(m, seed, i);
	}
	/* Signing envelopes (side 1 left, 2 right; side 0 is constant 1) and the root sway. */
	synth_rng r;
	synth_rng_seed(&r, seed, 7);
	for (int side = 0; side < 3; side++)
		for (int k = 0; k < 2; k++) {
			s->env_f[side][k] = synth_rng_uniform(&r, 0.02, 0.05);
			s->env_ph[side][k] = synth_rng_uniform(&r, 0, 2 * M_PI);
		}
	const double sway[3] = { 8, 3, 6 };
	for (int a = 0; a < 3; a++) {
		s->sway_f[a] = synth_rng_uniform(&r, 0.01, 0.05);
		s->sway_ph[a] = synth_rng_uniform(&r, 0, 2 * M_PI);
		s->sway_amp[a] = sway[a];
	}
	return s;
}

void synth_skel_destroy(synth_skel **s)
{
	if (!s || !*s)
		return;
	free((*s)->m);
	free(*s);
	*s = NULL;
}

void synth_euler_zyx(const double deg[3], double r[9])
{
	double k = M_PI / 180.0;
	double cx = cos(deg[0] * k), sx = sin(deg[0] * k);
	double cy = cos(deg[1] * k), sy = sin(deg[1] * k);
	double cz = cos(deg[2] * k), sz = sin(deg[2] * k);
	/* Rz * Ry * Rx */
	r[0] = cz * cy;
	r[1] = cz * sy * sx - sz * cx;
	r[2] = cz * sy * cx + sz * sx;
	r[3] = sz * cy;
	r[4] = sz * sy * sx + cz * cx;
	r[5] = sz * sy * cx - cz * sx;
	r[6] = -sy;
	r[7] = cy * sx;
	r[8] = cy * cx;
}

/* Signing envelope in [0.1, 1]: 0.1 + 0.9 ((1 + s)/2)^2 with s the mean of two slow sinusoids;
 * a square of a band-limited signal stays band-limited (below 2 * 0.05 Hz). */
static double envelope(const synth_skel *s, int side, double t)
{
	if (side == 0)
		return 1.0;
	double v = 0.5 * (sin(2 * M_PI * s->env_f[side][0] * t + s->env_ph[side][0]) +
			  sin(2 * M_PI * s->env_f[side][1] * t + s->env_ph[side][1]));
	double u = 0.5 * (1.0 + v);
	return 0.1 + 0.9 * u * u;
}

void synth_skel_pose(const synth_skel *s, double t, double root_t[3], double *ang)
{
	double env[3];
	for (int side = 0; side < 3; side++)
		env[side] = envelope(s, side, t);
	for (int a = 0; a < 3; a++)
		root_t[a] = s->sway_amp[a] * sin(2 * M_PI * s->sway_f[a] * t + s->sway_ph[a]);
	for (size_t i = 0; i < s->n; i++) {
		const synth_marker *m = &s->m[i];
		for (int a = 0; a < 3; a++) {
			if (!m->is_joint) {
				ang[3 * i + a] = 0;
				continue;
			}
			double g = 0;
			for (int k = 0; k < SYNTH_GEST_TERMS; k++)
				g += m->gest_w[a][k] * sin(2 * M_PI * m->gest_f[a][k] * t + m->gest_ph[a][k]);
			ang[3 * i + a] = m->rest[a] + m->gest_amp[a] * env[m->side] * g;
		}
	}
}

static void mat_mul(const double a[9], const double b[9], double c[9])
{
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

static void mat_vec(const double a[9], const double v[3], double out[3])
{
	for (int i = 0; i < 3; i++)
		out[i] = a[3 * i] * v[0] + a[3 * i + 1] * v[1] + a[3 * i + 2] * v[2];
}

void synth_skel_fk(const synth_skel *s, const double root_t[3], const double *ang, double *rot,
		   double *pos)
{
	for (size_t i = 0; i < s->n; i++) {
		const synth_marker *m = &s->m[i];
		double *R = rot + 9 * i, *p = pos + 3 * i;
		if (m->parent < 0) {
			synth_euler_zyx(ang + 3 * i, R);
			for (int a = 0; a < 3; a++)
				p[a] = m->offset[a] + root_t[a];
			continue;
		}
		const double *Rp = rot + 9 * (size_t)m->parent, *pp = pos + 3 * (size_t)m->parent;
		double v[3];
		mat_vec(Rp, m->offset, v);
		for (int a = 0; a < 3; a++)
			p[a] = pp[a] + v[a];
		if (m->is_joint) {
			double L[9];
			synth_euler_zyx(ang + 3 * i, L);
			mat_mul(Rp, L, R);
		} else {
			memcpy(R, Rp, 9 * sizeof *R);
		}
	}
}
