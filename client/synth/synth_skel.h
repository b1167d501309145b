/* client/synth/synth_skel.h — the synthetic signer of mocap-synth: skeleton, joint classes, gestures, FK.
 *
 * A BVH/HTR-style joint hierarchy (Y up, the figure faces +Z, lengths in mm) plus Vicon-style surface
 * markers rigidly attached to joints. Joint angles are Euler angles in degrees applied as
 * R = Rz*Ry*Rx (column vectors, HTR "ZYX"); global(j) = global(parent) * T(offset + t_j) * R(angles_j).
 * Gesture angles are sums of sinusoids below each joint's class cut-off / 4, the arms modulated by a
 * slow band-limited "signing" envelope, so the FK positions stay (almost) inside region 1.
 */
#ifndef MOCAP_CLIENT_SYNTH_SKEL_H
#define MOCAP_CLIENT_SYNTH_SKEL_H

#include <stddef.h>
#include <stdint.h>

#define SYNTH_NAME_MAX 32
#define SYNTH_GEST_TERMS 3      /* sinusoids per gesture angle */
#define SYNTH_MAX_MARKERS 1024

/* Deterministic PRNG (xoshiro256** seeded through splitmix64). */
typedef struct synth_rng {
	uint64_t s[4];
} synth_rng;

/* Seed from (seed, stream): independent streams for independent parts (markers, envelopes). */
void synth_rng_seed(synth_rng *r, uint64_t seed, uint64_t stream);
uint64_t synth_rng_next(synth_rng *r);
/* Uniform in [lo, hi). */
double synth_rng_uniform(synth_rng *r, double lo, double hi);

typedef struct synth_marker {
	char name[SYNTH_NAME_MAX];
	int parent;             /* joint: parent joint index (-1 root); surface: the joint it rides on */
	int is_joint;           /* 1: segment origin (also an HTR segment); 0: surface marker */
	double offset[3];       /* joint: from the parent's origin in its frame; surface: in the joint's frame */
	double rest[3];         /* rest Euler angles (deg) x, y, z; joints only */
	const char *cls;        /* DESIGN section 1 class name (static string) */
	double cutoff_hz;       /* the class's cut-off */
	double strength_deg;    /* the class's region-2 strength (deg, RMS per axis) */
	double segment_mm;      /* lever arm that turns the strength into mm */
	int side;               /* 0 centre, 1 left, 2 right (selects the signing envelope) */
	/* gesture: angle_a(t) = rest_a + amp_a * env(t) * sum_i w_i sin(2 pi f_i t + ph_i) */
	double gest_amp[3];     /* deg */
	double gest_f[3][SYNTH_GEST_TERMS];
	double gest_w[3][SYNTH_GEST_TERMS];
	double gest_ph[3][SYNTH_GEST_TERMS];
} synth_marker;

typedef struct synth_skel {
	size_t n;               /* markers (joints and surface markers, parents first) */
	size_t n_joints;        /* of which joints */
	synth_marker *m;        /* n entries, owned */
	double env_f[3][2];     /* signing envelope per side: two slow sinusoids */
	double env_ph[3][2];
	double sway_f[3], sway_ph[3], sway_amp[3]; /* root translation (mm) */
} synth_skel;

/* Number of markers of the default upper-body skeleton, and the most this generator can make. */
size_t synth_skel_default_count(void);

/* Build the skeleton with n markers (0 = the default count): the default list, then finger
 * joints, then Vicon-style surface markers, then numbered extra surface markers; n below the
 * default keeps the first n. Gestures are drawn from seed (per marker, so the first n markers
 * move the same whatever n is). Returns NULL on n > SYNTH_MAX_MARKERS or out of memory.
 * Caller owns the result (synth_skel_destroy). */
synth_skel *synth_skel_create(size_t n, uint64_t seed);

/* Accepts NULL and *s == NULL; sets *s to NULL. */
void synth_skel_destroy(synth_skel **s);

/* Rotation matrix (row-major 3x3) R = Rz(deg[2]) * Ry(deg[1]) * Rx(deg[0]). */
void synth_euler_zyx(const double deg[3], double r[9]);

/* The gesture at time t (s): root translation root_t[3] (mm, added to the root offset) and the
 * Euler angles ang[3*n] (deg) of every joint (surface entries get 0). */
void synth_skel_pose(const synth_skel *s, double t, double root_t[3], double *ang);

/* Forward kinematics of the clean pose: rot[9*n] global rotations (joints; surface entries copy
 * their joint's) and pos[3*n] global positions (mm) of every marker. */
void synth_skel_fk(const synth_skel *s, const double root_t[3], const double *ang, double *rot,
		   double *pos);

#endif
