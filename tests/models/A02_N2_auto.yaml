# A02 N = 2 as a user would write it: no integrator: key (the automatic choice).
# Made from models/benchmarks/A02_nfourbar_N2.yaml by removing that key; docs/benchmarks.md.
# IFToMM benchmark A02: the N-four-bar mechanism, N = 2 (5 links of 1 m, 1 kg).
# Written by tools/benchmark_models.py (see its header for the closed form); do not edit.
#
# Problem: M. Gonzalez, D. Dopico, U. Lugris, J. Cuadrado, "A benchmarking system for
# MBS simulation software: problem standardization and performance measurement",
# Multibody System Dynamics 16 (2006) 179-190; the library of computational benchmark
# problems of the IFToMM Technical Committee for Multibody Dynamics (problem A02).
# Cranks A_i B_i (A_i = (i, 0) fixed), couplers B_{i-1} B_i; cranks vertical at t = 0,
# B0 moving along +x at 1 m/s; gravity 9.81 m/s^2 along -y; no friction.
# The mechanism lies flat (singular positions) at t = 0.714, 1.228, 2.657, 3.171, 4.599, 5.113, 6.542, 7.056, 8.484, 8.998 s (first 10 s).
#
# Reference: the closed-form motion (one parallelogram, Jacobi elliptic functions,
# evaluated with 30 digits), which the library's reference time history follows.
name: A02 N-four-bar N=2

gravity: {g: 9.81, grade_percent: 0}

points:
  A0: {at: [0, 0], fixed: true}
  A1: {at: [1, 0], fixed: true}
  A2: {at: [2, 0], fixed: true}
  B0: [0, 1]
  B1: [1, 1]
  B2: [2, 1]

bodies:
  crank0: {points: [A0, B0], density: 1.0}   # 1 kg, 1 m
  crank1: {points: [A1, B1], density: 1.0}   # 1 kg, 1 m
  crank2: {points: [A2, B2], density: 1.0}   # 1 kg, 1 m
  coupler1: {points: [B0, B1], density: 1.0}
  coupler2: {points: [B1, B2], density: 1.0}

start: assembled
initial_velocity:
  B0.x: 1.0            # m/s; the others follow from the constraints

benchmark:
  source: "IFToMM multibody benchmark A02 (Gonzalez, Dopico, Lugris, Cuadrado 2006); reference: closed form, tools/benchmark_models.py"
  duration: 10          # s: the reference time
  dt: 1e-4               # s: the step of the digits target
  digits: 5.5              # correct significant digits required at dt
  reference:
    B0.x: 0.3284581115408154   # m
    B0.y: 0.944518538178601   # m
  reference_rates:
    B0.x: 1.423051470206944   # m/s
    B0.y: -0.494868845487043   # m/s
