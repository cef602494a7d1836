# Turek & Hron (2006) CSM3: the bar of CSM1 released from rest under gravity g = 2 m/s^2 (dynamic).
# Published (Turek & Hron 2006): uy(A) = -63.607e-3 +- 65.160e-3 [1.0995 Hz], ux(A) = -14.305e-3 +- 14.305e-3 [2.1991 Hz].
name: turek_hron_csm3
description: Turek-Hron CSM3, the bar released under gravity from rest, transient
mesh:
  builder: turek_hron
  refinement: 0
solid:
  materials:
    - kind: saint_venant_kirchhoff
      domain: flag
      density: 1000.0          # kg/m^3
      youngs_modulus: 1.4e6    # Pa: E = 2 mu (1 + nu) with mu_s = 0.5e6 Pa, nu = 0.4
      poisson_ratio: 0.4
  gravity: [0.0, -2.0]         # m/s^2
  boundary_conditions:
    - kind: clamped
      boundaries: [flag_clamp]
time:
  mode: transient
  scheme: bdf2
  dt: 0.005                    # s
  end: 10.0                    # s: about 11 periods of the first bending mode
output:
  fields: [displacement]
  quantities:
    - {kind: point_value, name: ux_A, field: displacement, component: x, point: [0.6, 0.2]}
    - {kind: point_value, name: uy_A, field: displacement, component: y, point: [0.6, 0.2]}
