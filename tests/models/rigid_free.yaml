# A rigid (hardtail-like, no suspension) free-running bike for tests/test_free.c: a frame
# carrying the rider's mass, two wheels, a crank with a chain constraint to the rear
# wheel, the rider's torque of the crank angle, drag and rolling resistance. Its masses
# are parameters so that the test can make the crank and the wheels massless.
name: rigid free-running bike

parameters:
  torque: {value: 42, min: 0, max: 200, unit: "N m", doc: "mean crank torque T0 (N m)"}
  grade: {value: 2, min: -30, max: 30, unit: "%", doc: "road grade (%)"}
  crank_mass: {value: 0.5, unit: "kg", doc: "crank and chainrings (kg)"}
  crank_inertia: {value: 0.0024, unit: "kg m^2", doc: "about the bottom bracket (kg m^2)"}
  wheel_mass: {value: 2.0, unit: "kg", doc: "each wheel (kg)"}
  wheel_inertia: {value: 0.11, unit: "kg m^2", doc: "each wheel (kg m^2)"}
  frame_mass: {value: 80, unit: "kg", doc: "frame and rider (kg)"}
  crr: {value: 0.012, unit: "-", doc: "rolling resistance coefficient"}

gravity: {g: 9.81, grade_percent: grade}

points:
  "1": [1.050, 0.630]
  "2": [1.050, 0.330]
  "4": [0.000, 0.630]
  "5": [0.000, 0.330]
  "10": [0.415, 0.300]
  "11": [0.415, 0.470]

bodies:
  front_wheel: {points: [2, 1], local: [[0, 0], [0, 0.3]], mass: wheel_mass, com: [0, 0], inertia: wheel_inertia}
  rear_wheel: {points: [5, 4], local: [[0, 0], [0, 0.3]], mass: wheel_mass, com: [0, 0], inertia: wheel_inertia}
  frame:
    points: [10, 2, 5]
    local: [[0, 0], [0.635, 0.030], [-0.415, 0.030]]
    mass: frame_mass
    com: [0.05, 0.60]
    gyration: 0.30
  crank: {points: [10, 11], local: [[0, 0], [0.17, 0]], mass: crank_mass, com: [0, 0], inertia: crank_inertia}

coordinates:
  phi_front: {angle: [2, 1]}
  phi_rear: {angle: [5, 4]}
  theta: {angle: [10, 11], relative_to: frame, axis_deg: 90, sense: cw}

wheels:
  front: {body: front_wheel, hub: 2, radius: 0.33, angle: phi_front}
  rear: {body: rear_wheel, hub: 5, radius: 0.33, angle: phi_rear}

torques:
  rider: {body: crank, reaction: frame, mean: torque, ripple: 1, harmonic: 2, angle: theta,
          theta_origin: horizontal}

chain:
  ring: {body: crank, centre: 10, teeth: 38}
  cog: {body: rear_wheel, centre: 5, teeth: 14}
  torque: rider
  model: constraint

resistance:
  drag: {body: frame, rho: 1.2, cda: 0.45}
  rolling: {crr: crr}

initial_velocity: {theta: 8.8}
independent: [theta]
