name: hanging chain
gravity: {g: 9.81, grade_percent: 0}
points:
  P0: {at: [0, 0], fixed: true}
  P1: [0.0707, -0.0707]
  P2: [0.1414, -0.1414]
  P3: [0.2121, -0.2121]
  P4: [0.2828, -0.2828]
  P5: [0.3535, -0.3535]
  P6: [0.4242, -0.4242]
  P7: [0.4949, -0.4949]
  P8: [0.5656, -0.5656]
  P9: [0.6363, -0.6363]
  P10: [0.7070, -0.7070]
bodies:
  link1: {points: [P0, P1], mass: 0.1, inertia: 1e-4}
  link2: {points: [P1, P2], mass: 0.1, inertia: 1e-4}
  link3: {points: [P2, P3], mass: 0.1, inertia: 1e-4}
  link4: {points: [P3, P4], mass: 0.1, inertia: 1e-4}
  link5: {points: [P4, P5], mass: 0.1, inertia: 1e-4}
  link6: {points: [P5, P6], mass: 0.1, inertia: 1e-4}
  link7: {points: [P6, P7], mass: 0.1, inertia: 1e-4}
  link8: {points: [P7, P8], mass: 0.1, inertia: 1e-4}
  link9: {points: [P8, P9], mass: 0.1, inertia: 1e-4}
  link10: {points: [P9, P10], mass: 0.1, inertia: 1e-4}
start: assembled
integrator: rmatrix
