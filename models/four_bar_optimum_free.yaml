# The four-bar reference bike's optimum, free-running (docs/free-running.md): generated from models/four_bar_optimum.yaml by the same rules as
# models/single_pivot_free.yaml: no driver (the crank is free, starting at 84 rpm), the
# rider's torque T0 (1 - cos 2 theta) of the crank's angle, the chain an inextensible upper
# run (a constraint, freewheel) instead of the gear relation and the prescribed chain
# force, drag and rolling resistance. Everything else is models/four_bar_optimum.yaml's.
name: four-bar (Horst link) reference bike optimum, free-running

parameters:
  # operating conditions (as the single-pivot bike; no bounds, so not optimized)
  torque: {value: 42, unit: "N m", doc: "mean crank torque T0 (N m); T = T0 (1 - cos 2 theta)"}
  grade: {value: 6, unit: "%", doc: "road grade (%)"}
  wheel_radius: {value: 0.33, unit: "m", doc: "26 x 2.1 in tyre (m)"}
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
  upper_body_mass: {value: 48.816, unit: "kg", doc: "head, arms and trunk (kg): 72 kg less both legs"}
  # the study's Table 7: free design variables, frame-local (m)
  x9L: {value: 0.0387673092, min: 0.025, max: 0.055, unit: "m", design: true, doc: "shock eye on the frame, x (m)"}
  y9L: {value: 0.095, min: 0.075, max: 0.095, unit: "m", design: true, doc: "shock eye on the frame, y (m)"}
  x16L: {value: -9.91195179e-23, min: -0.030, max: 0.000, unit: "m", design: true, doc: "main pivot, x (m)"}
  y16L: {value: 0.0396510486, min: 0.000, max: 0.100, unit: "m", design: true, doc: "main pivot, y (m)"}
  x17L: {value: 0.0120309438, min: -0.030, max: 0.020, unit: "m", design: true, doc: "rocker pivot, x (m)"}
  y17L: {value: 0.25572603, min: 0.220, max: 0.260, unit: "m", design: true, doc: "rocker pivot, y (m)"}
  L7_16: {value: 0.365, min: 0.365, max: 0.385, unit: "m", design: true, doc: "chain stay, main pivot to Horst pivot (m)"}
  # the study's Table 7: fixed link lengths (m)
  L5_7: {value: 0.045, unit: "m", doc: "axle to Horst pivot (m)"}
  L5_8: {value: 0.371, unit: "m", doc: "axle to seat-stay/rocker pivot (m)"}
  L7_8: {value: 0.345, unit: "m", doc: "Horst pivot to seat-stay/rocker pivot (m)"}
  L8_17: {value: 0.115, unit: "m", doc: "rocker: seat-stay pivot to rocker pivot (m)"}
  L8_18: {value: 0.170, unit: "m", doc: "rocker: seat-stay pivot to shock eye (m)"}
  L17_18: {value: 0.075, unit: "m", doc: "rocker: rocker pivot to shock eye (m)"}
  # linear densities of the links (kg/m): masses follow the lengths
  rho_rear_triangle: {value: 1.2, doc: "seat stays + dropouts, per m of triangle perimeter (kg/m)"}
  rho_chain_stay: {value: 1.6, doc: "the pair of chain stays (kg/m)"}
  rho_rocker: {value: 0.8, doc: "the pair of rocker plates, per m of perimeter (kg/m)"}
  # the shock, matched to the single-pivot bike by tools/match_shock
  shock_rate: {value: 69133, unit: "N/m", doc: "shock spring rate (N/m), matched: tools/match_shock"}
  shock_damping: {value: 1844.10, unit: "N s/m", doc: "shock damping (N s/m), matched: tools/match_shock"}
  shock_sag: {value: 0.2217, unit: "m", doc: "shock eye-to-eye length at static sag (m), matched"}
  shock_length_min: {value: 0.1942, unit: "m", doc: "shock eye-to-eye length fully compressed (m)"}
  shock_length_max: {value: 0.2309, unit: "m", doc: "shock eye-to-eye length fully extended (m)"}

gravity: {g: 9.81, grade_percent: grade}

points:
  "1": [1.050, 0.630]   # front wheel, a point on the wheel 0.3 m above the hub
  "2": [1.050, 0.330]   # front hub
  "3": [1.350, 0.330]   # front wheel, a point 0.3 m ahead of the hub
  "4": [0.001, 0.630]   # rear wheel, a point 0.3 m above the hub
  "5": [0.001, 0.330]   # rear hub
  "6": [-0.299, 0.330]  # rear wheel, a point 0.3 m behind the hub
  "7": [0.0452, 0.3214] # Horst pivot (chain stay to rear triangle)
  "8": [0.2821, 0.5721] # seat stay to rocker
  "9": [0.460, 0.380]   # shock eye on the frame
  "10": [0.415, 0.300]  # bottom bracket
  "11": [0.415, 0.470]  # right pedal (right crank at top dead centre)
  "12": [0.638, 0.884]  # right knee
  "13": [0.210, 0.969]  # hip
  "14": [0.415, 0.130]  # left pedal
  "15": [0.441, 0.599]  # left knee
  "16": [0.415, 0.370]  # main pivot (chain stay to frame)
  "17": [0.395, 0.550]  # rocker pivot on the frame
  "18": [0.4496, 0.6014] # shock eye on the rocker, above the rocker pivot

bodies:
  front_wheel:
    points: [2, 1, 3]
    local: [[0, 0], [0, 0.3], [0.3, 0]]
    mass: 1.8            # kg: rim, tyre, tube, spokes, hub
    com: [0, 0]
    inertia: 0.11        # kg m^2: ~1.1 kg of rim and tyre at ~0.31 m
  frame:
    points: [10, 2, 9, 13, 16, 17]
    local: [[0, 0], [0.635, 0.030], [x9L, y9L], [hip_x, hip_y], [x16L, y16L], [x17L, y17L]]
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
    points: [5, 7, 8]      # seat stays and dropouts: axle, Horst pivot, rocker end
    lengths: [L5_7, L5_8, L7_8]
    density: rho_rear_triangle
  chain_stay:
    points: [16, 7]        # the Horst-link bar
    length: L7_16
    density: rho_chain_stay
  rocker:
    points: [17, 8, 18]    # the spring-damper triangle
    lengths: [L8_17, L17_18, L8_18]
    density: rho_rocker

coordinates:
  phi_front: {angle: [2, 1]}
  phi_rear: {angle: [5, 4]}
  theta: {angle: [10, 11], relative_to: frame, axis_deg: 90, sense: cw}
  s: {distance: [18, 9]}

wheels:
  front: {body: front_wheel, hub: 2, radius: wheel_radius, angle: phi_front}
  rear: {body: rear_wheel, hub: 5, radius: wheel_radius, angle: phi_rear}

angle_relations:
  - name: left crank opposite the right
    vector: [10, 14]
    relative_to: right_crank
    angle_deg: 180

# no driver: the crank turns as the rider, the legs and the chain make it
initial_velocity: {theta: 8.79645943}   # rad/s: 84 rpm

springs:
  shock: {between: [18, 9], rate: shock_rate, damping: shock_damping, sag_length: shock_sag,
          length_min: shock_length_min, length_max: shock_length_max}  # the bumpers act beyond

torques:
  rider: {body: right_crank, reaction: frame, mean: torque, ripple: 1, harmonic: 2,
          angle: theta, theta_origin: horizontal}

chain:
  ring: {body: right_crank, centre: 10, teeth: 38}
  cog: {body: rear_wheel, centre: 5, teeth: 14, cassette: [11, 12, 14, 16, 18, 21, 24, 28, 32]}
  torque: rider
  model: constraint
  freewheel: true

resistance:
  drag: {body: frame, rho: 1.2, cda: 0.45}
  rolling: {crr: 0.012}

shock: shock
independent: [s, theta]
