# A01 as a user would write it: no angle coordinate, no independent: key (the solver
# chooses among the Cartesian coordinates of P1). Made from models/benchmarks/A01 by
# removing those two keys; docs/benchmarks.md.
# IFToMM benchmark A01: the simple pendulum.
#
# Problem: M. Gonzalez, D. Dopico, U. Lugris, J. Cuadrado, "A benchmarking system for MBS
# simulation software: problem standardization and performance measurement", Multibody
# System Dynamics 16 (2006) 179-190; the library of computational benchmark problems of the
# IFToMM Technical Committee for Multibody Dynamics (problem A01): a lumped mass of 1 kg on
# a massless link of 1 m, gravity 9.81 m/s^2 along -y, released at rest with the link
# horizontal, P1 at (+1, 0).
#
# Reference: the closed-form motion, sin(psi/2) = k sn(K(k) - sqrt(g/L) t | k^2),
# k = sin(pi/4), psi the link's angle from the lowest position (tools/benchmark_models.py
# evaluates it with 30 digits); period 4 K(k) sqrt(L/g) = 2.367841 s.
name: A01 simple pendulum

gravity: {g: 9.81, grade_percent: 0}

points:
  O: {at: [0, 0], fixed: true}
  P1: {at: [1, 0], mass: 1.0}   # kg: the lumped mass

bodies:
  link: {points: [O, P1], mass: 0}   # massless; P1's mass is lumped into it

# The R-matrix method integrates phi (with the automatic choice it would switch between
# P1.x and P1.y twice a swing, and converges only at first order: docs/benchmarks.md).

start: assembled

benchmark:
  source: "IFToMM multibody benchmark A01 (Gonzalez, Dopico, Lugris, Cuadrado 2006); reference: closed form, tools/benchmark_models.py"
  duration: 10       # s: the reference time
  dt: 1e-3           # s: the step of the digits target
  digits: 3.9        # correct significant digits required at dt
  reference:
    P1.x: 0.2750874625761169    # m
    P1.y: -0.9614192050991251   # m
