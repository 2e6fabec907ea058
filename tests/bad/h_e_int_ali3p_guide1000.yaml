# An in-line slider-crank: a crank turning at constant speed drives a piston along a
# straight guide on the ground through a connecting rod; a spring-damper on the piston.
#
#   crank  O-A  r = 0.10 m, about the fixed point O
#   rod    A-B  l = 0.30 m
#   piston B-C  0.08 m block; B slides on the guide line through O and G (the x axis),
#               and the piston does not turn (a prismatic joint)
#
# Drawn at crank angle theta = 30 deg: A = r (cos 30, sin 30) = (0.0866025, 0.05),
# B = (r cos theta + sqrt(l^2 - r^2 sin^2 theta), 0) = (0.3824065, 0). The piston's
# position is then x_B(theta) = r cos theta + sqrt(l^2 - r^2 sin^2 theta) at every crank
# angle (the closed form the tests check). The spring-damper runs from C to the fixed
# point E = (0.7, 0); its free length is its drawn length 0.2375935 m.
name: slider_crank

parameters:
  cadence: {value: 120, min: 0, max: 600, unit: rpm, doc: crank speed}
  spring_rate: {value: 500, min: 0, max: 100000, unit: N/m, doc: piston spring rate}

gravity: {g: 9.81, grade_percent: 0}

points:
  O: {at: [0, 0], fixed: true}      # crank pivot, on the guide line
  G: {at: [1000, 0], fixed: true}      # a second point of the guide line
  E: {at: [0.7, 0], fixed: true}    # spring anchor
  A: [0.0866025, 0.05]              # crank pin
  B: [0.3824065, 0]                 # piston pin
  C: [0.4624065, 0]                 # piston's front

bodies:
  crank: {points: [O, A], length: 0.1, density: 2.0}  # 0.2 kg bar
  rod: {points: [A, B], length: 0.3, density: 1.0}    # 0.3 kg bar
  piston: {points: [B, C], mass: 0.5, inertia: 1e-3} # kg, kg m^2

sliders:
  guide: {body: piston, point: B, guide: ground, line: [O, G]}

coordinates:
  theta: {angle: [O, A]}   # crank angle from the x axis, ccw (rad)

driver:
  coordinate: theta
  initial_deg: 30
  cadence_rpm: cadence     # 120 rpm = 4 pi rad/s

springs:
  piston_spring:
    between: [C, E]
    rate: spring_rate      # N/m
    damping: 2             # N s/m
    free_length: 0.2375935 # m, as drawn

shock: piston_spring
start: assembled

# The closed form at t = 0.3 s (theta = 30 deg + 4 pi rad/s x 0.3 s = 246 deg): a check of
# the joints' kinematics on every backend (`bobsim benchmark models/slider_crank.yaml`).
benchmark:
  source: "closed form of the in-line slider-crank: x_B = r cos(theta) + sqrt(l^2 - r^2 sin^2(theta))"
  duration: 0.3       # s
  dt: 1e-3            # s
  digits: 12          # the natural solver keeps the joints to round-off
  reference:
    B.x: 0.24507858322199882    # m
    A.x: -0.040673664307580015  # m: r cos(theta)
    A.y: -0.09135454576426011   # m: r sin(theta)
integrator: ali3p
