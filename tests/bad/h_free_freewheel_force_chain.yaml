# The single-pivot reference bike of bobsim (10 bodies, 15 points, 34 coordinates).
#
# A 26" cross-country full-suspension bike of the late 1990s with a seated 72 kg rider
# (1.78 m) climbing a 6 % grade at 84 rpm in 38 x 14. Point numbers are the study's
# (Gonzalez, Cuadrado, Gonzalez, Dopico, MUSME 2008). Every number is explained in
# docs/reference-bikes.md. The shock's rate and damping, the main pivot's height and the
# shock's frame mount (its sag length following, the leverage ratio at sag kept in
# 2.0-3.5) are the one fit of the project: identified by `tools/identify.sh` (with
# `tools/calibrate`) from the study's own fixed-leg result (mean -6.61 mm, amplitude
# 7.61 mm, phase lag 91 crank deg, damper power 10.3 W; docs/fidelity.md), the gear
# relation (relative angles) and the crank angle's origin (horizontal) chosen by the
# study's conclusions; everything else is a choice made before and
# independently of any result.
#
# Frame-local coordinates (the frame's `local` below): origin at the bottom bracket
# (point 10), x forward, y up with the frame in its reference attitude. The drawn global
# positions are that frame placed with the bottom bracket at (0.415, 0.300) m, rear hub at
# (0, 0.33) m; they are only the start of the assembly.
name: single pivot reference bike

parameters:
  cadence: {value: 84, min: 20, max: 200, unit: "rpm", doc: "crank speed (rpm)"}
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
  - name: gear 38 x 14
    vector: [5, 4]
    relative_to: rear_triangle
    sense: cw
    input: theta
    ratio: chain                # the chain's ring / cog teeth, 38 / 14
  - name: left crank opposite the right
    vector: [10, 14]
    relative_to: right_crank
    angle_deg: 180

# theta is the crank's angle from the frame's x axis (theta_origin: horizontal, the
# reading the identification chose, docs/fidelity.md): the torque T0 (1 - cos 2 theta)
# peaks with the cranks vertical, and the fixed-leg pose has the right crank horizontal
# and forward (the drawn pedal and knees above are only the start of the assembly)
driver: {coordinate: theta, initial_deg: 0, cadence_rpm: cadence, theta_origin: horizontal}

springs:
  shock: {between: [8, 9], rate: shock_rate, damping: shock_damping, sag_length: shock_sag,
          length_min: shock_length_min, length_max: shock_length_max}  # the bumpers act beyond

torques:
  rider: {body: right_crank, reaction: frame, mean: torque, ripple: 1, harmonic: 2}

chain:
  ring: {body: right_crank, centre: 10, teeth: 38}
  cog: {body: rear_wheel, centre: 5, teeth: 14, cassette: [11, 12, 14, 16, 18, 21, 24, 28, 32]}
  torque: rider
  freewheel: true

shock: shock
independent: [s]
