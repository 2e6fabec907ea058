#ifndef BOB_NATURAL_INTERNAL_H
#define BOB_NATURAL_INTERNAL_H

/* bobsim: the natural-coordinate solver (the study's method), internal header of sim/natural/.
 *
 * Coordinates. q holds the global x, y of every point (shared points are the joints)
 * followed by the model's extra coordinates: angles (of a vector, measured from an axis
 * of the ground or of a body) and distances. Point p sits at q[2p], q[2p+1], extra
 * coordinate c at q[2 npoints + c].
 *
 * Constraints Phi(q, t) = 0, one kind per physical fact:
 *   bar       |r_j - r_i|^2 - L^2                       a body's two basis points
 *   tied      r_k - r_i - a u - b R90 u, u = r_j - r_i   a body's further points (2 rows)
 *   fixed     r_k - r_0                                  a point fixed to the ground (2 rows)
 *   angle     cross(Rot(beta) E u, v)                    v = r_b - r_a is at angle beta from
 *             the axis E u of a body (or a fixed axis); beta = beta0 + c q_k + w t is linear
 *             in one coordinate and time. It defines angle coordinates, gears (the rear wheel
 *             relative to the rear triangle follows the crank) and fixed relative angles,
 *             and has no singular position (d Phi / d beta = -w.v ~ -|w||v|).
 *   distance  |r_b - r_a|^2 - s^2                         a distance coordinate s
 *   rolling   y_hub - R and x_hub + R phi - c0             no-slip rolling on y = 0
 *   driver    theta - theta0 - omega t                     the rheonomic crank driver
 *   on line   cross(r_j - r_i, r_k - r_i)                a slider's point k on the line
 *             through i and j; with an angle row (relative angle fixed) it is a prismatic
 *             joint. Bilinear, so gamma = 2 cross(u', w') is exact.
 *   chain     w_r (nu - phi_r) + w_c (phi_c - nu) + L - c0  the free-running variant's
 *             inextensible upper run (chain.c): the sprockets' absolute angles and the run's
 *             tangent length; its multiplier is the chain's tension
 * Each kind gives its residual, its Jacobian row, Phi_t, and gamma = Phi'' - Phi_q q''
 * (the part of the acceleration equation not proportional to q''), all analytic.
 *
 * Mass. A body's kinetic energy is exactly quadratic in the velocities of its two basis
 * points with a constant 4x4 matrix (its further points carry no mass), so M is
 * assembled once and never changes. Extra coordinates carry no mass.
 *
 * Dynamics in independent coordinates. The coordinates split into f independent ones z
 * (the model's choice, e.g. the shock length, or picked by QR with column pivoting of the
 * Jacobian) and dependent ones d. Given z and t:
 *   position      Newton on Phi(d; z, t) = 0 (LU of Phi_d)
 *   velocity      Phi_d d' = -Phi_t - Phi_z z'
 *   projection    q' = R z' + S: Phi_d R_d = -Phi_z, R_z = I
 *   acceleration  q'' = R z'' + a0 with Phi_d a0_d = -gamma, a0_z = 0
 *   motion        (R^T M R) z'' = R^T (Q - M a0)
 * The trapezoidal rule integrates z: z1 = z0 + h z0' + h^2/4 (z0'' + z1''),
 * z1' = z0' + h/2 (z0'' + z1''); Newton on z1 with a tangent matrix from finite
 * differences of z''(z, z') that is kept while it converges fast. (Garcia de Jalon and
 * Bayo 1994, chapters on natural coordinates, the R-matrix method, the trapezoidal rule.)
 *
 * Forces Q come from the shared load evaluation (sim/mechanics.c): a force f at point p
 * of a body with basis i, j and p - r_i = a u + b R90 u gives Q_i += (1 - a) f + b R90 f,
 * Q_j += a f - b R90 f; a torque tau gives the pair +-tau R90 u / |u|^2 at j and i.
 * Linear algebra: the dependent block Phi_d (~4 non-zeros a row) is factored by
 * SuiteSparse's KLU, analysed once per partition; later factorizations keep KLU's pivot
 * order while it stays well conditioned, either through a compiled pivot-free LU on that
 * order (fixed_lu.c, the default) or through klu_refactor (the reference path,
 * bob_natural_set_path); the rest is LAPACK (QR with column pivoting for rank and
 * partition, least squares for the assembly where its Jacobian is nearly rank deficient,
 * small dense solves); the assembly's minimum-norm corrections otherwise come from a
 * Cholesky factorization of J J^T on the fast path (position.c).
 */

#include "natural.h"

#include <klu.h>

typedef enum cons_kind {
    C_BAR,
    C_TIED,
    C_FIXED,
    C_ANGLE,
    C_DISTANCE,
    C_ROLL_Y,
    C_ROLL_X,
    C_DRIVER,
    C_ON_LINE,
    C_CHAIN
} cons_kind;

extern const char *const nat_cons_name[];

typedef struct cons {
    cons_kind kind;
    int row;     /* first row */
    int i, j, k; /* points (bar: i, j; tied: basis i, j and point k; fixed: k; rolling: hub i;
                    on line: the line's i, j and the point k) */
    double a, b; /* bar: L^2; tied: coefficients; fixed: position; rolling: R, c0;
                    on line: a = |r_j - r_i| (m) */
    /* angle: w = Rot(beta) E u (u = r_j - r_i, or E itself when i < 0), v = r_vb - r_va */
    int va, vb;
    double e[2];
    int qk;       /* coordinate index in q (angle: beta's coordinate, or -1) */
    double cq;    /* angle: d beta / d q_k; rolling: R sense; driver: - */
    double beta0; /* angle: rad; driver: theta0 */
    double omega; /* angle, driver: rad/s */
    int chain;    /* chain: index into nat_sys.chains */
    const bob_src *src;
    const char *owner; /* element name for messages */
} cons;

/* A sprocket's absolute angle phi = A(q) + sense q_k (chain.c): the direction of its
 * angle coordinate's reference axis (the basis vector i -> j of a body; i < 0: the
 * ground, a constant) plus the coordinate. */
typedef struct nat_sprocket {
    int qk;    /* the coordinate's index in q */
    int sense; /* +1, -1 */
    int i, j;  /* the reference body's basis points, -1 */
} nat_sprocket;

/* A chain constraint (chain.c): w_r (nu - phi_r) + w_c (phi_c - nu) + L - c0 = 0. */
typedef struct nat_chain {
    int index;            /* the model's chain */
    int ring, cog;        /* centre points */
    double r_ring, r_cog; /* m: pitch radii, for the run's tangent */
    double w_ring, w_cog; /* m: wrapping radii, N pitch / 2 pi with teeth (else the radii) */
    double sigma;         /* the upper run's branch, +-1 */
    double c0;            /* m: the drawn configuration's value */
    nat_sprocket ring_angle, cog_angle;
} nat_chain;

typedef struct nat_sys {
    const bob_model *m;
    int n, ncons, nrows;
    cons *c;
    double *mass; /* n x n, column-major */
    int *Mp, *Mi; /* the same, compressed columns (it is block-sparse and constant) */
    double *Mx;
    size_t *written; /* the Jacobian entries the constraints write (column-major index) */
    int nwritten;
    int *wheel_rows; /* per wheel: the row of its y_hub = R constraint */
    int *link_cons;  /* per angle relation: its constraint's index in c */
    int nchains;     /* chain constraints */
    nat_chain *chains;
    int *chain_rows; /* per model chain: the row of its constraint, -1 (a prescribed force) */
} nat_sys;

/* LU of Phi_d with a fixed pivot order (fixed_lu.c). */
typedef struct nat_flu {
    int valid, n, nnz, nentries;
    int *P, *Q;          /* row k of the permuted matrix is row P[k]; column k is column Q[k] */
    double *a;           /* n x n row-major: the factors L (unit, below) and U at the pattern */
    int *scatter;        /* the k-th input non-zero's place in a */
    int *entries;        /* the fill: places in a of the factors' entries not in the input */
    int *lstart, *lrows; /* per pivot k: rows i > k with L(i, k) != 0 */
    int *ustart, *ucols; /* per pivot k: columns j > k with U(k, j) != 0 */
    double *work;        /* n */
} nat_flu;

typedef struct nat {
    const bob_model *m;
    nat_sys *sys;
    int n, nr, nd, f;   /* coordinates, constraint rows, dependent, independent */
    int *rows;          /* the nd independent constraint rows used */
    int *dep, *ind;     /* dependent and independent coordinates */
    int auto_partition; /* 1: independent coordinates chosen here, may change */
    double t, h;
    double *q, *qd, *qdd;
    double *phi, *jac, *phit, *gamma; /* full system, nr rows */
    klu_common klu;                   /* sparse LU of Phi_d (SuiteSparse KLU) */
    klu_symbolic *sym;
    klu_numeric *num;
    int *Ap, *Ai, nnz; /* Phi_d's pattern, compressed columns */
    double *Ax;
    size_t *map;          /* Phi_d's k-th non-zero is jac[map[k]] */
    int fast;             /* 1: the compiled fixed-order LU and the R-matrix predictor (default);
                             0: the reference path (bob_natural_set_path), as of bobsim 0.2 */
    nat_flu flu;          /* with fast: Phi_d's factors */
    int position_once;    /* 1: nat_solve_position stops after one Newton correction (the
                             first evaluation of a fast step, which only steers the iteration) */
    int position_inexact; /* set when it did stop so (the evaluation is then not exact) */
    double *R;            /* n x f */
    double *a0;           /* n */
    double *Q;            /* n */
    double *MR;           /* n x f */
    double *rhs;          /* max(n, nr) */
    bob_load *loads;
    bob_load_set load_set;
    /* integrator */
    double *z0, *zd0, *zdd0, *tangent, *tlu; /* f, f, f, f x f, f x f */
    int *tpiv;
    int have_tangent;
    double pivot_ratio;     /* smallest over largest pivot of the last LU of Phi_d */
    double pivot_partition; /* the same, of the first LU after the partition was chosen */
    double *pos, *vel;      /* 2 npoints, for the shared load evaluation */
    double *save;           /* 3 n: the state at the start of a step */
    double *qdd_prev;       /* n: accelerations one step back, for the predictor */
    int have_prev;
    double violation, driver_power;
    double *wheel_load;  /* per wheel: the road's normal force (N, > 0 pushing) */
    double *link_torque; /* per angle relation: reaction torque on its vector's body (N m) */
    double *chain_tension; /* per chain: the constraint's tension (N, > 0 pulling), NAN */
    int *row_k;          /* per constraint row: its place among the rows used, -1 */
    int *wheel_k;        /* per wheel: its y_hub = R row's place among the rows used, -1 */
    bob_solver_stats stats;
} nat;

/* The reduced dynamics' handle (natural.h): the solver it evaluates. */
struct bob_reduced {
    nat *s;
};

/* ---- shared between the files of sim/natural/ (hidden from the library's users) ---- */
#define NAT_HIDDEN __attribute__((visibility("hidden")))

/* constraints.c */
NAT_HIDDEN double nat_angle_of(double x, double y);
NAT_HIDDEN double nat_wrap_pi(double a);
NAT_HIDDEN void nat_axis_of(const bob_model *m, int body, double axis, int *i, int *j, double e[2]);
NAT_HIDDEN double nat_axis_angle(const cons *c, const double *q);
NAT_HIDDEN double nat_vector_angle(const double *q, int a, int b);
NAT_HIDDEN void nat_approximate_q(const bob_model *m, double *q);
NAT_HIDDEN void nat_sys_free(nat_sys *s);
NAT_HIDDEN nat_sys *nat_sys_build(const bob_model *m, const double *q_approx);
/* nat_sys_build from the model's drawn positions (nat_approximate_q); NULL out of memory. */
NAT_HIDDEN nat_sys *nat_sys_build_drawn(const bob_model *m);
NAT_HIDDEN void nat_cmul(const double a[2], const double b[2], double out[2]);
NAT_HIDDEN void nat_sys_eval(const nat_sys *s, const double *q, const double *qd, double t,
                             double *phi, double *jac, double *phit, double *gamma);
NAT_HIDDEN const cons *nat_worst_constraint(const nat_sys *s, const double *q, double t,
                                            double *miss);
NAT_HIDDEN double nat_max_abs(const double *x, int n);
NAT_HIDDEN void nat_body_mass(const bob_model *m, int body, double blk[4][4], int idx[4]);

/* chain.c */
NAT_HIDDEN void nat_chain_setup(const bob_model *m, int k, const double *q, nat_chain *ch);
NAT_HIDDEN int nat_chain_columns(const nat_chain *ch, int *cols);
/* Residual (m), the Jacobian row's values in nat_chain_columns' order, gamma (m/s^2);
 * returns 0 when the sprockets overlap (no upper run). */
NAT_HIDDEN int nat_chain_eval(const nat_chain *ch, const double *q, const double *qd, double *phi,
                              double *jrow, double *gamma);

/* partition.c */
NAT_HIDDEN int nat_qr_rank(double *A, int nr, int nc, int *perm);
NAT_HIDDEN void nat_free(nat *s);
NAT_HIDDEN nat *nat_new(const bob_model *m, const double *q_approx);
/* nat_new from the model's drawn positions (nat_approximate_q); NULL out of memory. */
NAT_HIDDEN nat *nat_new_drawn(const bob_model *m);
NAT_HIDDEN bob_status nat_partition(nat *s, bob_error *err);
NAT_HIDDEN int nat_analyze_dependent(nat *s);
NAT_HIDDEN int nat_factor_dependent(nat *s);
NAT_HIDDEN void nat_solve_dependent(nat *s, double *b, int nrhs);
NAT_HIDDEN void nat_solve_dependent_transposed(nat *s, double *b);

/* fixed_lu.c */
NAT_HIDDEN void nat_flu_free(nat_flu *f);
NAT_HIDDEN int nat_flu_compile(nat_flu *f, int n, const int *Ap, const int *Ai, const int *P,
                               const int *Q);
NAT_HIDDEN double nat_flu_factor(nat_flu *f, const double *Ax);
NAT_HIDDEN void nat_flu_solve(nat_flu *f, double *b, int nrhs);
NAT_HIDDEN void nat_flu_solve_transposed(nat_flu *f, double *b);

/* position.c */
NAT_HIDDEN bob_status nat_solve_position(nat *s);
NAT_HIDDEN void nat_split_state(const bob_model *m, const double *q, const double *qd, double *pos,
                                double *vel);
NAT_HIDDEN void nat_generalized_forces(nat *s);
/* The generalized forces of one load on the x, y of its body's basis points: val[e] on
 * q[idx[e]]; returns their count (0 for a load on the ground). */
NAT_HIDDEN int nat_load_forces(const bob_model *m, const double *q, const bob_load *l, int idx[4],
                               double val[4]);
NAT_HIDDEN void nat_solve_velocity(nat *s);
NAT_HIDDEN void nat_solve_a0(nat *s);
NAT_HIDDEN void nat_mass_times(const nat *s, const double *x, double *y);
NAT_HIDDEN bob_status nat_assemble(nat *s, bob_error *err);
NAT_HIDDEN bob_status nat_start(const bob_model *m, nat **out, bob_error *err);
NAT_HIDDEN void nat_fill_initial(const nat *s, bob_initial *out);

/* rmatrix.c */
NAT_HIDDEN bob_status nat_evaluate(nat *s, double *zdd);
NAT_HIDDEN bob_status nat_evaluate_at(nat *s, const double *z, const double *zd, double *zdd);
NAT_HIDDEN void nat_wheel_loads(nat *s);

#endif
