# Transient fluid with a manufactured solution that Taylor-Hood P2-P1 represents exactly in space, so every
# error is the time integrator's (tests/test_fluid_mms.py: observed temporal orders of bdf1 and bdf2).
#
# Domain [0, 1] x [0, 0.5] m (mesh builder rectangle), density rho = 1 kg/m^3, viscosity mu = 0.1 Pa s.
# Exact solution, with T = end = 1 s:
#   u = (g(t) phi(y), 0),  phi(y) = y (1 - y),  p = 0,  g(t) = (t / T)**6   (at rest at t = 0, with g'(0) = 0).
# u depends on y only and has no y component, so div u = 0 and the convective term (grad u) u vanishes; the
# momentum equation rho du/dt - mu lap u + grad p = rho f has x component rho g' phi - mu g phi'' = rho f_x
# (phi'' = -2), so
#   f_x = phi(y) g'(t) + 2 (mu / rho) g(t) = 6 phi(y) (t/T)**5 / T + 0.2 (t/T)**6   [m/s^2],  f_y = 0
# (fluid.body_force is per unit mass; with rho = 1 it equals the force density rho f).
# Boundaries: no slip at y = 0 (phi(0) = 0), the exact velocity on x = 0 and x = 1, and the do-nothing (zero
# traction) condition at y = 0.5, where the exact traction sigma.n = (mu g phi'(1/2), -p + 2 mu du_y/dy) = (0, 0):
# exact there, and it fixes the pressure level. Backflow stabilisation is off (not part of the exact problem).
# Control value: u_x(0.5, 0.25) = 0.1875 g(t), 0.1875 at t = 1 s.
name: fluid_mms_transient
description: manufactured transient channel flow u = (t^6 y (1 - y), 0), p = 0 (temporal order check)
mesh:
  builder: rectangle
  refinement: 0
  parameters: {length: 1.0, height: 0.5, size: 0.1}
fluid:
  density: 1.0             # kg/m^3
  viscosity: 0.1           # Pa s
  boundary_conditions:
    - kind: no_slip
      boundaries: [bottom]
    - kind: velocity       # u = g(t) (phi(y), 0)
      boundaries: [left, right]
      value: ["y * (1 - y)", 0.0]
      time_function: {kind: power, T: 1.0, p: 6}
    - kind: pressure       # sigma.n = 0 is the exact traction at y = 0.5
      boundaries: [top]
      value: 0.0
      backflow_stabilization: 0.0
  body_force:
    - value: ["y * (1 - y) * 1.0 * 6", 0.0]     # phi(y) g'(t) = phi(y) 6 (t/T)**5 / T  (phi * rho * 6 / rho)
      time_function: {kind: power, T: 1.0, p: 5}
    - value: [0.2, 0.0]                          # 2 (mu / rho) g(t) = 0.2 (t/T)**6
      time_function: {kind: power, T: 1.0, p: 6}
time:
  mode: transient
  scheme: bdf2
  dt: 0.05
  end: 1.0
output:
  fields: []
  quantities:
    - {kind: point_value, name: ux_mid, field: velocity, point: [0.5, 0.25], component: x}    # exact 0.1875 g(t)
    - {kind: point_value, name: uy_mid, field: velocity, point: [0.5, 0.25], component: y}    # exact 0
    - {kind: point_value, name: p_mid, field: pressure, point: [0.5, 0.25], component: scalar}  # exact 0
    - {kind: point_value, name: ux_top, field: velocity, point: [0.3, 0.5], component: x}     # exact 0.25 g(t)
