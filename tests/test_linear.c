/* Linear analysis on more than one degree of freedom, the static equilibrium from a
 * horizontal start, and the frequency response end to end.
 *
 * Physics checked, each against a closed form computed here from the model's numbers:
 * - a two-mass spring chain with non-proportional damping (tests/models/two_mass_chain.yaml):
 *   the eigenvalues are the roots of det(lambda^2 M + lambda C + K) (found here by
 *   Durand-Kerner on the quartic), so the natural and damped frequencies and damping
 *   ratios to 1e-6; the complex mode shapes x2 / x1 = (k2 + lambda c2) / (m2 lambda^2 +
 *   c2 lambda + k2), amplitude and phase; the carriages' kinetic-energy shares m |x|^2;
 *   the shock's stroke |x2 - x1| and its share of the elastic energy k2 |x2 - x1|^2 over
 *   k1 |x1|^2 + k2 |x2 - x1|^2 (in [0, 1]);
 * - a double pendulum drawn horizontally (90 degrees from hanging): its static
 *   equilibrium is hanging (a globalized Newton: the Jacobian of the static force is
 *   singular at the horizontal), its two frequencies are those of det(K - w^2 M) = 0,
 *   0.42655 and 1.14411 Hz, its shapes in phase and in counter-phase with the closed-form
 *   ratio, its bars' kinetic-energy shares;
 * - the single pendulum drawn horizontally: hanging, omega = sqrt(3 g / 2 L);
 * - the shock's static response per N m of the driven oscillator, +1 / (R k) (the spring
 *   lengthens), and its response to the torque's second harmonic, `bobsim modes --frf` end
 *   to end through the CSV at seven cadences on both sides of the resonance: forcing
 *   frequency 2 x cadence, amplitude (1 / R) / |k - m W^2 + i c W|, phase lag
 *   atan2(c W, k - m W^2) in forcing degrees, and half that in crank degrees; undamped,
 *   the lag exactly 0 below the resonance and 180 forcing degrees above it (the response
 *   real and negative) at 61 cadences;
 * - a torque without a harmonic prints n/a, not NaN; a model without a shock prints no
 *   shock columns; the bike's shock PE share is in [0, 1].
 */
#include "modes.h"
#include "natural.h"
#include "testutil.h"

#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static int point_q(const bob_model *m, const char *name, int y)
{
    for (int p = 0; p < m->npoints; p++)
        if (strcmp(m->points[p].name, name) == 0) return 2 * p + y;
    return -1;
}

static int body_index(const bob_model *m, const char *name)
{
    for (int b = 0; b < m->nbodies; b++)
        if (strcmp(m->bodies[b].name, name) == 0) return b;
    return -1;
}

/* The roots of the monic polynomial of degree n (coefficients c[0] + c[1] x + ... +
 * x^n) by the Durand-Kerner iteration. */
static void poly_roots(const double complex *c, int n, double complex *root)
{
    for (int k = 0; k < n; k++)
        root[k] = cpow(0.4 + 0.9 * I, k) * 10;
    for (int it = 0; it < 2000; it++) {
        double moved = 0;
        for (int k = 0; k < n; k++) {
            double complex p = 1, x = root[k];
            for (int j = n - 1; j >= 0; j--)
                p = p * x + c[j];
            double complex q = 1;
            for (int j = 0; j < n; j++)
                if (j != k) q *= x - root[j];
            double complex d = p / q;
            root[k] -= d;
            moved = fmax(moved, cabs(d) / fmax(1.0, cabs(root[k])));
        }
        if (moved < 1e-15) break;
    }
}

static void chain_modes(void)
{
    bob_model *m = test_load("tests/models/two_mass_chain.yaml", -1, NULL, 0);
    bob_modes md;
    bob_error err = {0};
    if (bob_modes_compute(m, &md, &err) != BOB_OK) {
        CHECK(0, "chain modes: %s", err.msg);
        bob_model_free(m);
        return;
    }
    const double m1 = 2, m2 = 1, k1 = 3000, k2 = 1500, c1 = 4, c2 = 12;
    /* det = (m1 l^2 + (c1 + c2) l + k1 + k2)(m2 l^2 + c2 l + k2) - (c2 l + k2)^2, monic */
    double a[3] = {k1 + k2, c1 + c2, m1}, b[3] = {k2, c2, m2}, p[5] = {0};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            p[i + j] += a[i] * b[j];
    p[0] -= k2 * k2;
    p[1] -= 2 * c2 * k2;
    p[2] -= c2 * c2;
    double complex c[4], root[4], up[2];
    for (int k = 0; k < 4; k++)
        c[k] = p[k] / p[4];
    poly_roots(c, 4, root);
    int nu = 0;
    for (int k = 0; k < 4; k++)
        if (cimag(root[k]) > 0 && nu < 2) up[nu++] = root[k];
    CHECK(nu == 2, "%d oscillatory roots of the quartic", nu);
    if (nu == 2 && cabs(up[0]) > cabs(up[1])) {
        double complex t = up[0];
        up[0] = up[1];
        up[1] = t;
    }
    CHECK(md.f == 2 && md.nmodes == 2, "%d coordinates, %d modes", md.f, md.nmodes);
    int x1 = md.coord[0] == point_q(m, "P1", 0) ? 0 : 1, x2 = 1 - x1;
    CHECK(md.coord[x1] == point_q(m, "P1", 0) && md.coord[x2] == point_q(m, "P2", 0),
          "the coordinates are P1.x and P2.x");
    int b1 = body_index(m, "cart1"), b2 = body_index(m, "cart2");
    /* the reduced mass matrix: the carriages' masses, uncoupled */
    CHECK_NEAR(md.mbar[x1 + x1 * 2], m1, 1e-9, "reduced mass of x1");
    CHECK_NEAR(md.mbar[x2 + x2 * 2], m2, 1e-9, "reduced mass of x2");
    CHECK_NEAR(md.mbar[x1 + x2 * 2], 0.0, 1e-9, "reduced mass coupling");
    CHECK_NEAR(md.mbar[x2 + x1 * 2], 0.0, 1e-9, "reduced mass coupling");
    for (int k = 0; nu == 2 && md.nmodes == 2 && k < 2; k++) {
        const bob_mode *mo = &md.mode[k];
        double complex l = up[k];
        double wn = cabs(l);
        printf("chain mode %d: %.6f Hz (closed form %.6f), zeta %.6f (%.6f)\n", k + 1, mo->freq_hz,
               wn / (2 * M_PI), mo->zeta, -creal(l) / wn);
        CHECK_NEAR(mo->freq_hz / (wn / (2 * M_PI)), 1.0, 1e-6, "natural frequency / closed form");
        CHECK_NEAR(mo->damped_hz / (cimag(l) / (2 * M_PI)), 1.0, 1e-6, "damped frequency");
        CHECK_NEAR(mo->zeta, -creal(l) / wn, 1e-6, "damping ratio");
        /* the shape, normalized to its largest entry, and its phases */
        double complex v[2] = {1, (k2 + l * c2) / (m2 * l * l + c2 * l + k2)};
        double complex ref = cabs(v[1]) > cabs(v[0]) ? v[1] : v[0];
        v[0] /= ref;
        v[1] /= ref;
        CHECK_NEAR(mo->shape[x1], cabs(v[0]), 1e-5, "|x1| of the shape");
        CHECK_NEAR(mo->shape[x2], cabs(v[1]), 1e-5, "|x2| of the shape");
        double dphase = mo->shape_deg[x1] - carg(v[0]) * 180 / M_PI;
        dphase -= 360 * round(dphase / 360);
        CHECK(fabs(dphase) < 1e-3, "phase of x1: %.5f vs %.5f deg", mo->shape_deg[x1],
              carg(v[0]) * 180 / M_PI);
        dphase = mo->shape_deg[x2] - carg(v[1]) * 180 / M_PI;
        dphase -= 360 * round(dphase / 360);
        CHECK(fabs(dphase) < 1e-3, "phase of x2: %.5f vs %.5f deg", mo->shape_deg[x2],
              carg(v[1]) * 180 / M_PI);
        double e1 = m1 * creal(v[0] * conj(v[0])), e2 = m2 * creal(v[1] * conj(v[1]));
        CHECK_NEAR(mo->body_energy[b1], e1 / (e1 + e2), 1e-6, "cart 1's kinetic-energy share");
        CHECK_NEAR(mo->body_energy[b2], e2 / (e1 + e2), 1e-6, "cart 2's kinetic-energy share");
        double complex ds = v[1] - v[0];
        double p1 = k1 * creal(v[0] * conj(v[0])), p2 = k2 * creal(ds * conj(ds));
        CHECK_NEAR(mo->shock_stroke, cabs(ds), 1e-6, "shock stroke |x2 - x1|");
        CHECK_NEAR(mo->shock_energy, p2 / (p1 + p2), 1e-6, "shock's share of the elastic energy");
        CHECK(mo->shock_energy >= 0 && mo->shock_energy <= 1, "PE share %g", mo->shock_energy);
    }
    bob_modes_free(&md);
    bob_model_free(m);
}

static void double_pendulum(void)
{
    bob_model *m = test_load("tests/models/double_pendulum.yaml", -1, NULL, 0);
    bob_error err = {0};
    bob_initial eq;
    /* drawn horizontally: the static force's Jacobian is singular there */
    if (bob_natural_equilibrium(m, &eq, &err) != BOB_OK) {
        CHECK(0, "double pendulum from 90 degrees: no equilibrium: %s", err.msg);
        bob_model_free(m);
        return;
    }
    int p1 = point_q(m, "P1", 0), p2 = point_q(m, "P2", 0);
    CHECK(fabs(eq.pos[p1]) < 1e-9 && fabs(eq.pos[p1 + 1] + 1) < 1e-9, "P1 at (%g, %g)", eq.pos[p1],
          eq.pos[p1 + 1]);
    CHECK(fabs(eq.pos[p2]) < 1e-9 && fabs(eq.pos[p2 + 1] + 2) < 1e-9, "P2 at (%g, %g)", eq.pos[p2],
          eq.pos[p2 + 1]);
    bob_initial_free(&eq);
    bob_modes md;
    if (bob_modes_compute(m, &md, &err) != BOB_OK) {
        CHECK(0, "double pendulum modes: %s", err.msg);
        bob_model_free(m);
        return;
    }
    const double g = 9.81, M11 = 4.0 / 3, M12 = 0.5, M22 = 1.0 / 3, K11 = 1.5 * g, K22 = 0.5 * g;
    double det = M11 * M22 - M12 * M12, bb = K11 * M22 + K22 * M11;
    double mu[2] = {(bb - sqrt(bb * bb - 4 * det * K11 * K22)) / (2 * det),
                    (bb + sqrt(bb * bb - 4 * det * K11 * K22)) / (2 * det)};
    CHECK(md.f == 2 && md.nmodes == 2, "%d coordinates, %d modes", md.f, md.nmodes);
    int t1 = md.coord[0] == 2 * m->npoints ? 0 : 1, t2 = 1 - t1; /* phi1 is coordinate 0 */
    int b1 = body_index(m, "bar1"), b2 = body_index(m, "bar2");
    /* the reduced mass matrix in the absolute angles at hanging: M above */
    CHECK_NEAR(md.mbar[t1 + t1 * 2], M11, 1e-9, "reduced mass of theta1 (kg m^2)");
    CHECK_NEAR(md.mbar[t2 + t2 * 2], M22, 1e-9, "reduced mass of theta2");
    CHECK_NEAR(md.mbar[t1 + t2 * 2], M12, 1e-9, "reduced mass coupling");
    CHECK_NEAR(md.mbar[t2 + t1 * 2], M12, 1e-9, "reduced mass coupling");
    for (int k = 0; md.nmodes == 2 && k < 2; k++) {
        const bob_mode *mo = &md.mode[k];
        double fn = sqrt(mu[k]) / (2 * M_PI);
        printf("double pendulum mode %d: %.6f Hz (closed form %.6f)\n", k + 1, mo->freq_hz, fn);
        CHECK_NEAR(mo->freq_hz / fn, 1.0, 1e-6, "double pendulum frequency / closed form");
        CHECK(fabs(mo->zeta) < 1e-6, "undamped: zeta %g", mo->zeta);
        double r = (K11 - mu[k] * M11) / (mu[k] * M12); /* theta2 / theta1 */
        double v1 = fabs(r) > 1 ? 1 / r : 1.0, v2 = fabs(r) > 1 ? 1.0 : r;
        CHECK_NEAR(mo->shape[t1], fabs(v1), 1e-5, "|theta1| of the shape");
        CHECK_NEAR(mo->shape[t2], fabs(v2), 1e-5, "|theta2| of the shape");
        double rel = mo->shape_deg[t1] - mo->shape_deg[t2]; /* 0: in phase, 180: counter */
        CHECK(fabs(cos(rel * M_PI / 180) - (r > 0 ? 1 : -1)) < 1e-6,
              "mode %d: the bars %s phase (relative phase %.3f deg)", k + 1,
              r > 0 ? "in" : "in counter-", rel);
        double e1 = v1 * v1 / 3;   /* bar 1 about O: m L^2 / 3 */
        double vc = v1 + 0.5 * v2; /* bar 2's centre moves L theta1' + L/2 theta2' */
        double e2 = vc * vc + v2 * v2 / 12;
        CHECK_NEAR(mo->body_energy[b1], e1 / (e1 + e2), 1e-6, "bar 1's kinetic-energy share");
        CHECK_NEAR(mo->body_energy[b2], e2 / (e1 + e2), 1e-6, "bar 2's kinetic-energy share");
    }
    bob_modes_free(&md);
    bob_model_free(m);

    /* the single pendulum drawn horizontally */
    m = test_load("models/pendulum.yaml", -1, NULL, 0);
    if (bob_natural_equilibrium(m, &eq, &err) != BOB_OK) {
        CHECK(0, "pendulum from 90 degrees: %s", err.msg);
    } else {
        int p = point_q(m, "P", 0);
        CHECK(fabs(eq.pos[p]) < 1e-9 && fabs(eq.pos[p + 1] + 1) < 1e-9, "P at (%g, %g)", eq.pos[p],
              eq.pos[p + 1]);
        bob_initial_free(&eq);
    }
    if (bob_modes_compute(m, &md, &err) != BOB_OK) {
        CHECK(0, "pendulum modes: %s", err.msg);
    } else {
        CHECK_NEAR(md.mode[0].freq_hz * 2 * M_PI / sqrt(1.5 * 9.81), 1.0, 1e-6,
                   "pendulum omega / sqrt(3 g / 2 L)");
        bob_modes_free(&md);
    }
    bob_model_free(m);
}

/* The oscillator's shock response per N m at forcing W (rad/s): amplitude (m) and lag. */
static void oscillator_response(double W, double *amplitude, double *lag_deg)
{
    const double meff = 4.0 + 0.05 / 0.09, k = 2000, c = 30, R = 0.3;
    double re = k - meff * W * W, im = c * W;
    *amplitude = (1 / R) / hypot(re, im);
    *lag_deg = atan2(im, re) * 180 / M_PI;
}

static void static_and_frf(const char *bobsim)
{
    bob_model *m = test_load("tests/models/driven_oscillator_h2.yaml", -1, NULL, 0);
    bob_modes md;
    bob_error err = {0};
    if (bob_modes_compute(m, &md, &err) != BOB_OK) {
        CHECK(0, "oscillator modes: %s", err.msg);
    } else {
        CHECK(md.static_per_nm > 0, "the spring lengthens under the torque: %g m per N m",
              md.static_per_nm);
        CHECK_NEAR(md.static_per_nm / (1 / (0.3 * 2000)), 1.0, 1e-6, "static per N m / (1 / R k)");
        CHECK(md.harmonic == 2, "harmonic %d", md.harmonic);
        bob_modes_free(&md);
    }
    bob_model_free(m);

    char dir[] = "/tmp/bobsim_frfXXXXXX", cmd[4096], line[512];
    if (!mkdtemp(dir)) {
        CHECK(0, "no temporary directory");
        return;
    }
    snprintf(cmd, sizeof cmd,
             "'%s' modes tests/models/driven_oscillator_h2.yaml --frf 30:150:7 --csv %s/f.csv "
             ">/dev/null && cat %s/f.csv",
             bobsim, dir, dir);
    FILE *f = popen(cmd, "r");
    int rows = 0;
    if (f && fgets(line, sizeof line, f)) {
        CHECK(strcmp(line, "cadence_rpm,forcing_Hz,amplitude_mm_per_Nm,phase_lag_forcing_deg,"
                           "phase_lag_crank_deg\n") == 0,
              "CSV header: %s", line);
        double rpm, hz, amp, lag, crank;
        while (fscanf(f, "%lf,%lf,%lf,%lf,%lf", &rpm, &hz, &amp, &lag, &crank) == 5) {
            double W = 2 * rpm * 2 * M_PI / 60, a, l;
            oscillator_response(W, &a, &l);
            CHECK_NEAR(rpm, 30 + 20 * rows, 1e-9, "cadence grid");
            CHECK_NEAR(hz, W / (2 * M_PI), 1e-5, "forcing frequency = 2 x cadence");
            CHECK_NEAR(amp / (a * 1e3), 1.0, 1e-6, "amplitude / closed form");
            CHECK_NEAR(lag, l, 2e-3, "phase lag (forcing deg) against atan2(c W, k - m W^2)");
            CHECK_NEAR(crank, l / 2, 2e-3, "phase lag (crank deg) = forcing deg / 2");
            rows++;
        }
    }
    if (f) CHECK(pclose(f) == 0, "bobsim modes --frf failed");
    CHECK(rows == 7, "%d rows of the frequency response", rows);

    /* a torque without a harmonic: n/a with the reason, no NaN */
    snprintf(cmd, sizeof cmd,
             "sed 's/harmonic: 2}/harmonic: 0}/' tests/models/driven_oscillator_h2.yaml > "
             "%s/h0.yaml && '%s' modes %s/h0.yaml --frf 60:90:3 --csv %s/h0.csv 2>&1; "
             "echo \"exit $?\"; cat %s/h0.csv",
             dir, bobsim, dir, dir, dir);
    int nan = 0, na = 0, ok = 0;
    if ((f = popen(cmd, "r"))) {
        while (fgets(line, sizeof line, f)) {
            nan |= strstr(line, "nan") != NULL;
            na += strstr(line, "n/a") != NULL;
            ok |= strcmp(line, "exit 0\n") == 0;
        }
        pclose(f);
    }
    CHECK(ok && !nan && na >= 7, "harmonic 0: exit 0 %d, NaN printed %d, n/a lines %d", ok, nan,
          na);

    /* undamped: the response 1 / (R (k - m W^2)) is real, so the lag is exactly 0 below
     * the resonance and 180 deg (half a forcing cycle, 90 crank deg) above it, where the
     * response's imaginary part is a signed zero and the lag must still come out as 180 */
    snprintf(cmd, sizeof cmd,
             "sed 's/damping: 30,/damping: 0,/' tests/models/driven_oscillator_h2.yaml > "
             "%s/u.yaml && '%s' modes %s/u.yaml --frf 30:150:61 --csv %s/u.csv >/dev/null && "
             "tail -n +2 %s/u.csv",
             dir, bobsim, dir, dir, dir);
    int urows = 0, above = 0;
    if ((f = popen(cmd, "r"))) {
        double rpm, hz, amp, lag, crank;
        const double meff = 4.0 + 0.05 / 0.09, k = 2000;
        while (fscanf(f, "%lf,%lf,%lf,%lf,%lf", &rpm, &hz, &amp, &lag, &crank) == 5) {
            double W = 2 * rpm * 2 * M_PI / 60, want = k - meff * W * W > 0 ? 0.0 : 180.0;
            above += want > 0;
            CHECK(fabs(lag - want) < 1e-6 && fabs(crank - want / 2) < 1e-6,
                  "undamped at %g rpm: lag %g forcing deg, %g crank deg (want %g, %g)", rpm, lag,
                  crank, want, want / 2);
            urows++;
        }
        CHECK(pclose(f) == 0, "bobsim modes --frf on the undamped oscillator failed");
    }
    CHECK(urows == 61 && above > 20, "undamped: %d rows, %d above the resonance", urows, above);

    /* no shock: no shock columns; the bike's PE share in [0, 1] */
    snprintf(cmd, sizeof cmd,
             "'%s' modes tests/models/double_pendulum.yaml | grep -c -i shock; '%s' modes "
             "models/single_pivot.yaml | awk '$1 == 1 {print $6}'; rm -rf %s",
             bobsim, bobsim, dir);
    int shock_lines = -1;
    double share = NAN;
    if ((f = popen(cmd, "r"))) {
        if (fscanf(f, "%d %lf", &shock_lines, &share) != 2) share = NAN;
        pclose(f);
    }
    CHECK(shock_lines == 0, "%d lines about a shock for a double pendulum", shock_lines);
    CHECK(share >= 0 && share <= 1, "the bike's shock PE share %g", share);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_linear PATH_TO_BOBSIM\n");
        return 2;
    }
    chain_modes();
    double_pendulum();
    static_and_frf(argv[1]);
    return test_finish("test_linear");
}
