# A rigid (hardtail) free-running bike for the chain constraint's closed form
# (tests/test_free_engines.c): frame and seated rider lumped into one body carrying both
# hubs and the bottom bracket, two wheels rolling on a 5 % grade, one crank of (almost)
# no mass or inertia driven by the rider's torque T(theta) = T0 (1 - cos 2 theta) of the
# crank's own angle, and the chain an inextensible upper run (38 x 14 teeth, 1/2" pitch)
# with a freewheel. With the crank massless its torque balance is T = r_ring x tension
# at every instant, whatever the bike does. Geometry and masses as
# models/validation/pivot_bike.yaml, with the swing arm welded to the frame.
name: rigid free-running bike

gravity: {g: 9.81, grade_percent: 5}

points:
  F: [1.070, 0.330]    # front hub
  F1: [1.070, 0.630]   # a point on the front wheel 0.3 m above its hub
  R: [0.000, 0.330]    # rear hub
  R1: [0.000, 0.630]   # a point on the rear wheel 0.3 m above its hub
  B: [0.420, 0.300]    # bottom bracket
  C: [0.590, 0.300]    # crank pin (crank horizontal and forward)

bodies:
  front_wheel:
    points: [F, F1]
    local: [[0, 0], [0, 0.3]]
    mass: 1.8
    com: [0, 0]
    inertia: 0.11
  frame:
    points: [B, F, R]
    local: [[0, 0], [0.650, 0.030], [-0.420, 0.030]]
    mass: 71.5           # frame, swing arm and a seated rider, lumped
    com: [0.05, 0.75]
    gyration: 0.30
  rear_wheel:
    points: [R, R1]
    local: [[0, 0], [0, 0.3]]
    mass: 2.2
    com: [0, 0]
    inertia: 0.12
  crank:
    points: [B, C]
    length: 0.170
    mass: 0.001          # kg: almost none (an engine body needs some)
    com: [0.085, 0]
    inertia: 1.0e-6      # kg m^2

coordinates:
  phi_front: {angle: [F, F1]}
  phi_rear: {angle: [R, R1]}
  theta: {angle: [B, C], relative_to: frame, axis_deg: 90, sense: cw}

wheels:
  front: {body: front_wheel, hub: F, radius: 0.33, angle: phi_front}
  rear: {body: rear_wheel, hub: R, radius: 0.33, angle: phi_rear}

torques:
  rider: {body: crank, reaction: frame, mean: 40, ripple: 1, harmonic: 2, angle: theta,
          theta_origin: horizontal}

chain:
  ring: {body: crank, centre: B, teeth: 38}
  cog: {body: rear_wheel, centre: R, teeth: 14}
  torque: rider
  model: constraint
  freewheel: false     # T >= 0 never needs a push: the same tension as with a freewheel

resistance:
  drag: {body: frame, rho: 1.2, cda: 0.45}
  rolling: {crr: 0.012}

initial_velocity: {theta: 8.79645943}   # rad/s: 84 rpm
independent: [theta]
