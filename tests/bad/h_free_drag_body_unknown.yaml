# The single-pivot reference bike, free-running (docs/free-running.md): the same bike,
# rider and shock as models/single_pivot.yaml, but the crank is free (no driver), the
# rider's torque follows the crank's angle, the chain is an inextensible upper run (a
# constraint whose tension the solver finds, with a freewheel) instead of the gear
# relation and the prescribed chain force, and the bike's speed is a state, resisted by
# gravity on the grade, aerodynamic drag and rolling resistance. Everything else, and
# every number's explanation, is models/single_pivot.yaml's (docs/reference-bikes.md).
name: single pivot reference bike, free-running

parameters:
  torque: {value: 42, min: 0, max: 200, unit: "N m", doc: "mean crank torque T0 (N m); T = T0 (1 - cos 2 theta)"}
  grade: {value: 6, min: -30, max: 30, unit: "%", doc: "road grade (%)"}
  wheel_radius: {value: 0.33, min: 0.25, max: 0.40, unit: "m", doc: "26 x 2.1 in tyre (m)"}
  pivot_height: {value: 0, min: 0.0, max: 0.22, unit: "m", doc: "main pivot above the bottom bracket (m), identified"}
  shock_rate: {value: 34946.1, min: 20000, max: 400000, unit: "N/m", doc: "shock spring rate at sag (N/m), identified"}
  shock_damping: {value: 932.171, min: 100, max: 10000, unit: "N s/m", doc: "shock damping (N s/m), identified"}
  shock_mount_x: {value: 0.0680118, min: 0.02, max: 0.16, unit: "m", doc: "shock eye on the frame, frame-local x (m), identified"}
  shock_mount_y: {value: 0.200532, min: 0.20, max: 0.40, unit: "m", doc: "shock eye on the frame, frame-local y (m), identified"}
  shock_sag: {value: 0.154245, min: 0.12, max: 0.20, unit: "m", doc: "shock eye-to-eye length at static sag (m): the eyes' distance as drawn, so the bike sits at sag in its drawn attitude"}
  shock_length_max: {value: 0.166745, unit: "m", doc: "fully extended: sag + 12.5 mm (m)"}
  shock_length_min: {value: 0.116745, unit: "m", doc: "fully compressed: a 50 mm stroke, sag 25 % of it (m)"}
  # the rider (72 kg, 1.78 m; see docs/reference-bikes.md): as unknown as the shock, so
  # parameters too (no bounds: the optimizer never moves them); `bobsim sensitivity` shows
  # what each does. A segment's centre of mass and radius of gyration stay where they are
  # (the format has no expressions); its length and mass follow these.
  hip_x: {value: -0.2047, unit: "m", doc: "hip behind the bottom bracket, frame-local x (m); plausible -0.26 to -0.15"}
  hip_y: {value: 0.6694, unit: "m", doc: "hip above the bottom bracket, frame-local y (m); plausible 0.62 to 0.70 (the legs reach 0.71)"}
  crank_length: {value: 0.170, unit: "m", doc: "crank length (m); 0.165 to 0.180 on bikes of the time"}
  thigh_length: {value: 0.436, unit: "m", doc: "hip to knee (m); 0.245 of body height"}
  shank_length: {value: 0.470, unit: "m", doc: "knee to pedal (m): shank 0.246 of body height plus the foot to the pedal spindle"}
  thigh_mass: {value: 7.2, unit: "kg", doc: "one thigh (kg): 0.100 of body mass"}
  shank_mass: {value: 3.348, unit: "kg", doc: "one shank (kg): 0.0465 of body mass"}
  foot_mass: {value: 1.044, unit: "kg", doc: "one foot and shoe at the pedal (kg): 0.0145 of body mass"}
  crank_flywheel: {value: 0, min: 0, max: 1000, unit: "kg m^2", doc: "a flywheel on the crank (kg m^2), 0: none; the constrained model's constant cadence is its limit"}
  upper_body_mass: {value: 48.816, unit: "kg", doc: "head, arms and trunk (kg): 72 kg less both legs"}

gravity: {g: 9.81, grade_percent: grade}

points:
  "1": [1.050, 0.630]   # front wheel, a point on the wheel 0.3 m above the hub
  "2": [1.050, 0.330]   # front hub
  "3": [1.350, 0.330]   # front wheel, a point 0.3 m ahead of the hub
  "4": [0.000, 0.630]   # rear wheel, a point 0.3 m above the hub
  "5": [0.000, 0.330]   # rear hub
  "6": [-0.300, 0.330]  # rear wheel, a point 0.3 m behind the hub
  "7": [0.415, 0.300]   # main pivot (at the bottom bracket's height: pivot_height 0)
  "8": [0.330, 0.520]   # shock eye on the swing arm
  "9": [0.4831, 0.5005]  # shock eye on the frame
  "10": [0.415, 0.300]  # bottom bracket
  "11": [0.415, 0.470]  # right pedal (right crank at top dead centre)
  "12": [0.638, 0.884]  # right knee
  "13": [0.210, 0.969]  # hip
  "14": [0.415, 0.130]  # left pedal
  "15": [0.441, 0.599]  # left knee

bodies:
  front_wheel:
    points: [2, 1, 3]
    local: [[0, 0], [0, 0.3], [0.3, 0]]
    mass: 1.8            # kg: rim, tyre, tube, spokes, hub
    com: [0, 0]
    inertia: 0.11        # kg m^2: ~1.1 kg of rim and tyre at ~0.31 m
  frame:
    points: [10, 2, 7, 9, 13]
    local: [[0, 0], [0.635, 0.030], [0, pivot_height], [shock_mount_x, shock_mount_y], [hip_x, hip_y]]
    parts:
      - name: frame, fork, cockpit, seat, shock
        mass: 6.3
        com: [0.20, 0.30]
        gyration: 0.30
      - name: rider's upper body (head, arms, trunk)
        mass: upper_body_mass  # 72 kg less both legs (2 x 11.592 kg)
        com: [0.0223, 0.8964]  # 0.321 m from the hip along a trunk leaning 45 deg forward
        gyration: 0.254  # 0.496 x hip-shoulder length 0.513 m
  rear_wheel:
    points: [5, 4, 6]
    local: [[0, 0], [0, 0.3], [-0.3, 0]]
    mass: 2.3            # kg: with cassette
    com: [0, 0]
    inertia: 0.12
  right_crank:
    points: [10, 11]
    length: crank_length
    parts:
      - {name: arm, mass: 0.30, com: [0.085, 0], inertia: 0.000723}
      - {name: chainrings and spider, mass: 0.20, com: [0, 0], gyration: 0.065}
      - {name: flywheel, mass: 0, com: [0, 0], inertia: crank_flywheel}  # none unless set
  right_shank:
    points: [11, 12]       # pedal to knee: shank with the foot's mass at the pedal
    length: shank_length
    parts:
      - {name: shank, mass: shank_mass, com: [0.280, 0], gyration: 0.132}
      - {name: foot, mass: foot_mass, com: [0, 0], gyration: 0.05}
  right_thigh:
    points: [12, 13]       # knee to hip
    length: thigh_length
    mass: thigh_mass
    com: [0.247, 0]        # 0.433 of the length from the hip
    gyration: 0.141
  left_crank:
    points: [10, 14]
    length: crank_length
    density: 1.7647        # kg/m: a 0.30 kg arm
  left_shank:
    points: [14, 15]
    length: shank_length
    parts:
      - {name: shank, mass: shank_mass, com: [0.280, 0], gyration: 0.132}
      - {name: foot, mass: foot_mass, com: [0, 0], gyration: 0.05}
  left_thigh:
    points: [15, 13]
    length: thigh_length
    mass: thigh_mass
    com: [0.247, 0]
    gyration: 0.141
  rear_triangle:
    points: [5, 7, 8]      # the swing arm, in frame-local coordinates
    local: [[-0.415, 0.030], [0, pivot_height], [-0.085, 0.220]]
    mass: 1.6
    com: [-0.21, 0.10]
    inertia: 0.025

coordinates:
  phi_front: {angle: [2, 1]}
  phi_rear: {angle: [5, 4]}
  theta: {angle: [10, 11], relative_to: frame, axis_deg: 90, sense: cw}
  s: {distance: [8, 9]}

wheels:
  front: {body: front_wheel, hub: 2, radius: wheel_radius, angle: phi_front}
  rear: {body: rear_wheel, hub: 5, radius: wheel_radius, angle: phi_rear}

angle_relations:
  # no gear relation: the chain constraint below ties the rear wheel to the crank
  - name: left crank opposite the right
    vector: [10, 14]
    relative_to: right_crank
    angle_deg: 180

# no driver: the crank turns as the rider's torque, the legs' inertia and the chain's
# tension make it; the run starts at the constrained model's cadence (84 rpm)
initial_velocity: {theta: 8.79645943}   # rad/s: 84 rpm

springs:
  shock: {between: [8, 9], rate: shock_rate, damping: shock_damping, sag_length: shock_sag,
          length_min: shock_length_min, length_max: shock_length_max}  # the bumpers act beyond

# T = T0 (1 - cos 2 theta) as before, theta now the crank's current angle (from the
# horizontal, as the constrained model's driver reads it)
torques:
  rider: {body: right_crank, reaction: frame, mean: torque, ripple: 1, harmonic: 2,
          angle: theta, theta_origin: horizontal}

chain:
  ring: {body: right_crank, centre: 10, teeth: 38}
  cog: {body: rear_wheel, centre: 5, teeth: 14, cassette: [11, 12, 14, 16, 18, 21, 24, 28, 32]}
  torque: rider
  model: constraint   # the upper run is inextensible; its tension is the multiplier
  freewheel: true     # the chain only pulls: the cog overruns when it would push

# a seated cross-country rider on a mountain bike (docs/model-format.md, "resistance"):
# sea-level air, an upright rider's drag area, knobby tyres on a hard dirt road
resistance:
  drag: {body: rider, rho: 1.2, cda: 0.45}
  rolling: {crr: 0.012}

shock: shock
independent: [s, theta]
