# Turek & Hron (2006) CSM1: the bar alone, clamped at the cylinder, under gravity g = 2 m/s^2, static.
# Reference (../shared/reference/benchmarks.md): ux(A) = -7.187e-3 m, uy(A) = -6.610e-2 m.
name: turek_hron_csm1
description: Turek-Hron CSM1, static St. Venant-Kirchhoff bar under gravity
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
  mode: steady
  load_steps: 2                # full Newton diverges from rest at full load (measured); 2 increments converge
output:
  fields: [displacement]
  quantities:
    - {kind: point_value, name: ux_A, field: displacement, component: x, point: [0.6, 0.2]}
    - {kind: point_value, name: uy_A, field: displacement, component: y, point: [0.6, 0.2]}
