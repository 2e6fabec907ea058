/* bobsim: the in-memory planar mechanism model.
 *
 * A model is what a model file says, resolved to numbers: points, rigid bodies over
 * points, extra scalar coordinates (angles, distances), wheels rolling on the road
 * y = 0, prismatic joints (sliders), angle relations (gears, fixed relative angles), a rheonomic
 * driver, and force elements (spring-dampers, pedalling torques, the chain force, gravity on a
 * grade). Both solver backends read this structure and nothing else. All quantities are SI (m, kg,
 * s, rad, N); the road frame has x along the road (forward) and y normal to it.
 *
 * Ownership: bob_model_load / bob_model_new return a model that the caller frees with
 * bob_model_free. Elements refer to each other by index into the model's arrays.
 */
#ifndef BOB_MODEL_H
#define BOB_MODEL_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define BOB_NAME_MAX 48
#define BOB_BODY_MAX_POINTS 8
#define BOB_MSG_MAX 512
#define BOB_MAX_INIT_VEL 8
#define BOB_MAX_REFS 16
#define BOB_MAX_SPROCKETS 16 /* chainrings or cassette cogs a chain lists */

/* The library's version, "MAJOR.MINOR.PATCH" (BOBSIM_VERSION_* of bobsim.h give the
 * version a program was compiled against). */
const char *bob_version(void);

/* Status codes returned by every fallible bobsim function. */
typedef enum bob_status {
    BOB_OK = 0,
    BOB_ERR_INPUT = 2,          /* bad model file, option or geometry: the user's to fix */
    BOB_ERR_ASSEMBLY = 3,       /* the linkage cannot assemble / position problem fails */
    BOB_ERR_DIVERGED = 4,       /* a simulation failed after its start (either backend) */
    BOB_ERR_INTERNAL = 5,       /* a library call failed (allocation, LAPACK) */
    BOB_ERR_EQUILIBRIUM = 6,    /* no static equilibrium found */
    BOB_ERR_OUTPUT = 7,         /* an output file cannot be written, or is refused */
    BOB_INTERRUPTED_INT = 130,  /* stopped by SIGINT (128 + 2): what was done is written */
    BOB_INTERRUPTED_TERM = 143, /* stopped by SIGTERM (128 + 15) */
} bob_status;
/* These are the command line's exit statuses too: the table is in README.md. */

/* A human-readable error: "file:line: field: what is wrong". */
typedef struct bob_error {
    char msg[BOB_MSG_MAX];
} bob_error;

/* Source location of an element in its model file (line 0: not from a file). */
typedef struct bob_src {
    int line;
    char field[BOB_NAME_MAX * 2]; /* e.g. "bodies.frame.mass" */
} bob_src;

typedef struct bob_point {
    char name[BOB_NAME_MAX];
    double x, y; /* approximate global position (m); the assembly makes it exact */
    int fixed;   /* 1: fixed to the ground at exactly (x, y) */
    double mass; /* kg (>= 0): a point mass here; the file reader lumps it into the first
                    body through the point (mass, centre of mass, inertia) */
    bob_src src;
} bob_point;

/* A rigid body over two or more points. Its first two points are the basis of its
 * natural coordinates; further points are tied to them. */
typedef struct bob_body {
    char name[BOB_NAME_MAX];
    int npoints;
    int point[BOB_BODY_MAX_POINTS];       /* indices into bob_model.points */
    double local[BOB_BODY_MAX_POINTS][2]; /* exact body-local coordinates (m) */
    double mass;                          /* kg (>= 0; 0: a massless body, where the
                                             constraints leave no motion without inertia) */
    double com[2];                        /* centre of mass, body-local (m) */
    double inertia;                       /* about the centre of mass (kg m^2, >= 0) */
    bob_src src;
} bob_body;

/* Index meaning "the ground" where a body index is expected. */
#define BOB_GROUND (-1)

typedef enum bob_coord_kind {
    BOB_COORD_ANGLE = 1, /* angle of vector a->b from an axis of ref_body (or the ground) */
    BOB_COORD_DISTANCE,  /* distance |r_b - r_a| */
} bob_coord_kind;

/* An extra scalar coordinate of the natural-coordinate formulation. */
typedef struct bob_coord {
    char name[BOB_NAME_MAX];
    bob_coord_kind kind;
    int a, b;     /* points: the vector a->b, or the distance's ends */
    int ref_body; /* ANGLE: body whose local axis the angle is measured from, BOB_GROUND */
    double axis;  /* ANGLE: the reference axis, an angle in ref_body's local frame (rad) */
    int sense;    /* ANGLE: +1 counter-clockwise, -1 clockwise */
    bob_src src;
} bob_coord;

/* A wheel of radius R rolling without slip on the road y = 0: y_hub = R and
 * x_hub + R phi_ccw = const, phi_ccw the wheel's absolute counter-clockwise angle. */
typedef struct bob_wheel {
    char name[BOB_NAME_MAX];
    int body;      /* the wheel body */
    int hub;       /* point: the hub (wheel centre) */
    int coord;     /* an ANGLE coordinate of a vector on the wheel, measured from the ground */
    double radius; /* m (> 0) */
    bob_src src;
} bob_wheel;

/* An angle relation: the angle of vector a->b measured from axis 0 of ref_body in the
 * given sense equals offset + ratio * coordinate. With ratio 0 it
 * fixes a relative angle (e.g. the left crank 180 degrees from the right); with a
 * coordinate it is a gear (rear wheel relative to the rear triangle follows the crank). */
typedef struct bob_angle_link {
    char name[BOB_NAME_MAX];
    int a, b;      /* points: the vector a->b */
    int ref_body;  /* body (or BOB_GROUND) the angle is measured from */
    int sense;     /* +1 counter-clockwise, -1 clockwise */
    int coord;     /* input coordinate, or -1 for a fixed angle */
    double ratio;  /* d(angle)/d(coordinate) (-) */
    int from_chain; /* 1: ratio is the chain's ring teeth / cog teeth (the file's
                       `ratio: chain`), set when the chain is read */
    double offset; /* rad; NAN: taken from the approximate positions */
    int absolute;  /* 1: a gear between absolute angles: the vector's angle from the ground
                      follows the input vector's angle from the ground (the input then is
                      the coordinate bob_model_gear_absolute added) */
    bob_src src;
} bob_angle_link;

/* A prismatic joint (slider): point `point` of body `body` stays on the line through
 * points line_a and line_b of the guide (a body, or the ground: then both are fixed
 * points), and the body does not turn relative to the guide: the angle of its basis
 * vector (its first two points) from the vector line_a->line_b keeps its drawn value. */
typedef struct bob_slider {
    char name[BOB_NAME_MAX];
    int body;           /* the sliding body */
    int point;          /* its point kept on the line */
    int guide;          /* the guide body, or BOB_GROUND */
    int line_a, line_b; /* points of the guide the line runs through (m apart > 0) */
    bob_src src;
} bob_slider;

/* Where the crank angle theta (the forcing phase) has its zero: the driver's coordinate's
 * own zero, or the direction of its reference (the road, or the body it is measured
 * relative to) that the reading names. */
typedef enum bob_theta_origin {
    BOB_THETA_COORDINATE = -1, /* theta is the coordinate (no theta_origin in the file) */
    BOB_THETA_TOP = 0,         /* theta = 0 along the reference's local +y (top dead centre) */
    BOB_THETA_HORIZONTAL = 1   /* theta = 0 along the reference's local +x (crank forward) */
} bob_theta_origin;

/* Rheonomic driver: coordinate = origin + initial + speed t, the forcing phase
 * psi = theta = initial + speed t. With hold set (the "fixed legs" rider), the coordinate
 * stays at origin + initial while the forcing phase still advances. */
typedef struct bob_driver {
    int coord;        /* a coordinate index (an ANGLE) */
    double initial;   /* rad: theta at t = 0 */
    double speed;     /* rad/s */
    int hold;         /* 1: coordinate held at origin + initial */
    int theta_origin; /* a bob_theta_origin */
    double origin;    /* rad: the coordinate's value where theta = 0 (0 without theta_origin) */
    bob_src src;
} bob_driver;

/* The elastic law of a spring-damper (include/bobsim/spring.h gives each in closed form). */
typedef enum bob_spring_law {
    BOB_SPRING_LINEAR = 0,  /* tension rate (L - free_length) */
    BOB_SPRING_PROGRESSIVE, /* a coil whose rate rises linearly with compression */
    BOB_SPRING_AIR,         /* a gas spring: polytropic chambers on a piston */
} bob_spring_law;

/* Spring-damper between two points: its tension (> 0 pulls the points together) is the
 * elastic law's, plus the end-stop bumpers' beyond length_min / length_max, plus
 * damping dL/dt (include/bobsim/spring.h). */
typedef struct bob_spring {
    char name[BOB_NAME_MAX];
    int a, b;           /* points */
    double rate;        /* N/m (>= 0): LINEAR's rate; PROGRESSIVE's rate at the free length */
    double free_length; /* m; ignored when sag_length > 0 until the statics fix it */
    double damping;     /* N s/m (>= 0) */
    double sag_length;  /* m; > 0: the statics choose the free length (LINEAR, PROGRESSIVE)
                           or the air pressure (AIR) so that equilibrium has this length */
    bob_spring_law law;
    double progression;         /* PROGRESSIVE: the rate's rise over the stroke length_max -
                                   length_min, as a fraction of rate (-, >= 0) */
    double length_min;          /* m; > 0: fully compressed, the bottom-out bumper acts below */
    double length_max;          /* m; > 0: fully extended, the top-out bumper acts above; AIR: the
                                   chambers' volumes and pressure are given at this length */
    double bumper_rate;         /* N/m: a bumper's rate at first contact (0: no bumpers) */
    double bumper_depth;        /* m (> 0): the penetration over which a bumper's rate grows by
                                   bumper_rate: F = bumper_rate d (1 + d / bumper_depth) */
    double air_pressure;        /* AIR: gauge pressure of the positive chamber at length_max (Pa) */
    double air_volume;          /* AIR: positive chamber's volume at length_max (m^3, > 0) */
    double air_area;            /* AIR: piston area (m^2, > 0) */
    double air_exponent;        /* AIR: polytropic exponent n of p V^n = const (-, >= 1) */
    double air_negative_volume; /* AIR: negative chamber's volume at length_max (m^3; 0:
                                   none, the atmosphere acts behind the piston); it is
                                   equalized with the positive chamber there */
    bob_src src;
} bob_spring;

/* Pedalling torque on body, reaction on reaction_body (BOB_GROUND allowed):
 * T(psi) = mean (1 - ripple cos(harmonic psi)), psi the driver's phase (a function of
 * time), or, with an angle coordinate (coord >= 0, the free-running rider: no driver),
 * psi = theta the crank's current angle, read from that coordinate with the same
 * theta_origin as a driver's. With max_cadence > 0 the rider's torque-cadence relation
 * scales it by (1 - w / max_cadence), w the coordinate's rate (the linear torque-velocity
 * relation of cycling: docs/model-format.md, "torques"). */
typedef struct bob_torque {
    char name[BOB_NAME_MAX];
    int body;
    int reaction_body;
    double mean;   /* N m */
    double ripple; /* - (1 for the study's law) */
    int harmonic;  /* - (2 for the study's law) */
    int coord;     /* -1: psi is the driver's phase; else an ANGLE coordinate giving theta */
    int theta_origin;   /* with coord: a bob_theta_origin */
    double origin;      /* with coord: rad, the coordinate's value where theta = 0 */
    double max_cadence; /* rad/s (0: none): the cadence at which the torque falls to 0 */
    bob_src src;
} bob_torque;

/* How the chain acts. */
typedef enum bob_chain_model {
    BOB_CHAIN_FORCE = 0,  /* the study's: a prescribed pull T / ring_radius along the upper
                             run, the crank's speed set by a driver and the wheel's by a
                             gear relation */
    BOB_CHAIN_CONSTRAINT, /* the free-running variant: the upper run is inextensible,
                             r_ring phi_ring - r_cog phi_cog + L(q) = const (phi the
                             sprockets' absolute angles, L the run's tangent length), its
                             tension the constraint's multiplier */
} bob_chain_model;

/* Chain force along the upper common tangent of the chainring and cog circles, of
 * magnitude T / ring_radius with T a torque element's current value; or (model
 * BOB_CHAIN_CONSTRAINT) an inextensible upper run whose tension the solver finds. */
typedef struct bob_chain {
    int ring_body, ring_centre; /* body carrying the chainring, its centre point */
    double ring_radius;         /* m */
    int cog_body, cog_centre;   /* body carrying the cog, its centre point */
    double cog_radius;          /* m */
    int torque;                 /* index into torques */
    int ring_teeth, cog_teeth;  /* teeth of the sprockets in use (0: given by a radius) */
    double pitch;               /* m: chain pitch, with teeth */
    int nrings, ncogs;          /* the gears the drive offers (0: only the one in use) */
    int rings[BOB_MAX_SPROCKETS]; /* teeth of the chainrings, as listed */
    int cogs[BOB_MAX_SPROCKETS];  /* teeth of the cassette's cogs, as listed */
    int model;                    /* a bob_chain_model */
    int freewheel;                /* CONSTRAINT: 1 the chain only pulls (the cog's freewheel
                                     overruns when the tension would be negative), 0 it
                                     pushes too (a fixed gear) */
    int ring_coord, cog_coord;    /* CONSTRAINT: ANGLE coordinates of vectors on the ring's
                                     and the cog's bodies (the sprockets' rotations) */
    bob_src src;
} bob_chain;

/* Resistances to the bike's motion (the free-running variant; all 0: none).
 * Aerodynamic drag on drag_body at its centre of mass, along the road:
 * F = -0.5 rho cda (v - wind) |v - wind|, v the forward speed of that centre. Rolling
 * resistance at every wheel: a torque crr N R on the wheel opposing its rolling, N the
 * road's normal load on it (as the backend reports it), R its radius: its power is
 * -crr N v_hub, that of a force crr N at the contact opposing the motion. */
typedef struct bob_resistance {
    int drag_body; /* -1: no drag */
    double rho;    /* kg/m^3: air density */
    double cda;    /* m^2: drag area of rider and bike */
    double wind;   /* m/s: the air's speed along the road (> 0: a tailwind) */
    double crr;    /* -: rolling resistance coefficient (0: none) */
    bob_src src, drag_src, rolling_src;
} bob_resistance;

/* Pitch radius (m) of a sprocket of `teeth` teeth on a chain of pitch `pitch` (m):
 * pitch / (2 sin(pi / teeth)). */
double bob_sprocket_radius(int teeth, double pitch);

typedef struct bob_param {
    char name[BOB_NAME_MAX];
    double value;
    double lower, upper; /* bounds (NAN: none) */
    int design;          /* 1: a design variable the optimizer may vary (needs bounds) */
    char unit[16];       /* its unit as the file says ("m", "N/m", ...; "" unknown) */
    char doc[160];       /* its description */
    bob_src src;
} bob_param;

/* A benchmark's reference value: coordinate or point component q (an index into q), or
 * its rate, at the benchmark's reference time. */
typedef struct bob_reference {
    int q;        /* index into q */
    int rate;     /* 1: the value is q'(t) (m/s or rad/s), 0: q(t) (m or rad) */
    double value; /* the published (or closed-form) value */
    bob_src src;
} bob_reference;

/* A model that is a benchmark problem: its source, reference time and values, and the
 * step and accuracy its CTest check asks of the natural-coordinate solver. */
typedef struct bob_benchmark {
    char source[256]; /* where the problem and its reference values are published */
    double duration;  /* s: the reference time (0: the model is no benchmark) */
    double dt;        /* s: the step of the digits target */
    double digits;    /* correct significant digits the natural solver must reach at dt */
    int nref;
    bob_reference ref[BOB_MAX_REFS];
} bob_benchmark;

typedef struct bob_model {
    char name[128];
    char path[512]; /* the model file, "" when built in code */

    int npoints, nbodies, ncoords, nwheels, nlinks, ndrivers, nsprings, ntorques, nchains, nparams;
    int nsliders;
    bob_point *points;
    bob_body *bodies;
    bob_coord *coords;
    bob_wheel *wheels;
    bob_angle_link *links;
    bob_driver *drivers; /* at most one for now: it sets the forcing phase */
    bob_spring *springs;
    bob_torque *torques;
    bob_chain *chains;
    bob_param *params;
    bob_slider *sliders;

    bob_resistance resistance; /* drag and rolling (the free-running variant) */
    double gravity[2]; /* m/s^2, in the road frame (grade folded in) */
    double grade;      /* rise over run (-), for the record */

    int shock;      /* index of the measured spring-damper, -1: none */
    int brake_body; /* body carrying the rear brake's caliper (kinematics' anti-rise), -1: the
                       body carrying the rear axle */
    int start;      /* the model's start state: 0 default, 1 static equilibrium, 2 as
                       assembled (the values of bob_start) */
    int integrator; /* the natural backend's integrator: 0 automatic (the augmented
                       Lagrangian when the constraints are redundant at the start, else the
                       R-matrix method), 1 R-matrix method, 2 augmented Lagrangian (ALI3-P),
                       3 ALI3-P composed to fourth order (ALI3-P4: three sub-steps a step) */
    /* initial velocities: q' of coordinate vel_q[k] (an index into q: a point component or
     * an extra coordinate) is vel_value[k] (m/s or rad/s) before the velocity projection */
    int nvel;
    int vel_q[BOB_MAX_INIT_VEL];
    double vel_value[BOB_MAX_INIT_VEL];
    bob_src vel_src[BOB_MAX_INIT_VEL];
    bob_benchmark benchmark; /* the file's benchmark: section (duration 0: none) */
    int nindep;              /* independent coordinates requested (0: chosen automatically) */
    int indep[4];            /* their indices in the solver's q: see bob_model_coord_index */
} bob_model;

/* Indices into the solver's coordinate vector q: point p has x at 2p, y at 2p + 1, and
 * extra coordinate c is at 2 npoints + c. */
static inline int bob_model_ncoordinates(const bob_model *m)
{
    return m ? 2 * m->npoints + m->ncoords : 0; /* a NULL model has none */
}

bob_model *bob_model_new(void);
void bob_model_free(bob_model *m);

/* Appending elements (used by the loader and by tests that build models in code).
 * Each returns the new element's index and zero-fills it; -1 on allocation failure. */
int bob_model_add_point(bob_model *m, const char *name, double x, double y);
int bob_model_add_body(bob_model *m, const char *name);
int bob_model_add_coord(bob_model *m, const char *name, bob_coord_kind kind);
int bob_model_add_wheel(bob_model *m, const char *name);
int bob_model_add_link(bob_model *m, const char *name);
int bob_model_add_slider(bob_model *m, const char *name);
int bob_model_add_driver(bob_model *m);
int bob_model_add_spring(bob_model *m, const char *name);
int bob_model_add_torque(bob_model *m, const char *name);
int bob_model_add_chain(bob_model *m);
int bob_model_add_param(bob_model *m, const char *name, double value);

/* Lookup by name; -1 when absent. */
int bob_model_find_point(const bob_model *m, const char *name);
int bob_model_find_body(const bob_model *m, const char *name);
int bob_model_find_coord(const bob_model *m, const char *name);
int bob_model_find_spring(const bob_model *m, const char *name);
int bob_model_find_torque(const bob_model *m, const char *name);
int bob_model_find_param(const bob_model *m, const char *name);

/* Checks indices, signs and sizes; fills derived defaults. BOB_ERR_INPUT with a message
 * naming the element (and its file line) on failure. */
bob_status bob_model_check(const bob_model *m, bob_error *err);

/* Turns gear relation `link` (one with an input angle coordinate measured from a body)
 * into its absolute form: the vector's angle from the ground = offset + ratio x the input
 * vector's angle from the ground. Adds that angle as a coordinate named "<input>_abs" and
 * takes the offset from the drawing. BOB_ERR_INPUT when the relation is not such a gear. */
bob_status bob_model_gear_absolute(bob_model *m, int link, bob_error *err);

/* Sets the operating conditions: cadence (rpm, the driver's speed), mean pedalling torque
 * (N m, every torque element) and grade (%, gravity rotated into the road frame); NAN
 * leaves one as it is. BOB_ERR_INPUT when the model lacks the element or a value is out of
 * its range (bob_limits.h). */
bob_status bob_model_set_operating(bob_model *m, double cadence_rpm, double torque,
                                   double grade_percent, bob_error *err);

/* The forcing phase psi(t) = initial + speed t of driver 0 (0 without a driver). */
double bob_model_phase(const bob_model *m, double t);

/* The value driver 0 prescribes to its coordinate at t: origin + initial (+ speed t unless
 * held); 0 without a driver, NAN when m is NULL. */
double bob_model_driver_value(const bob_model *m, double t);

/* The coordinate value (rad) of driver 0's coordinate where theta = 0 under the reading
 * (a bob_theta_origin): sense x (the reading's direction - the coordinate's axis), wrapped
 * to (-pi, pi]; 0 for BOB_THETA_COORDINATE; NAN when m is NULL or coord is not one of its
 * coordinates. */
double bob_model_theta_origin_value(const bob_model *m, int coord, int reading);

/* Torque element k's value at time t (N m), for a torque without an angle coordinate. */
double bob_model_torque_value(const bob_model *m, int k, double t);

/* Torque element k's value (N m) at time t, crank angle theta (rad, from the torque's
 * theta_origin; used when the torque has an angle coordinate) and crank rate w (rad/s,
 * for max_cadence). */
double bob_model_torque_at(const bob_model *m, int k, double t, double theta, double w);

/* 1 when the model is the free-running variant: a chain that is a constraint. */
int bob_model_free_running(const bob_model *m);

/* The slot of point p in body b's list of points (0 .. npoints - 1), -1 if absent. */
int bob_body_point_slot(const bob_body *b, int p);

/* Index of a body containing point p (the first one), -1 if none. */
int bob_model_body_of_point(const bob_model *m, int p);

/* Writes "file:line: field: text" into err (printf-style text). */
void bob_error_set(bob_error *err, const bob_model *m, const bob_src *src, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

#ifdef __cplusplus
}
#endif

#endif
