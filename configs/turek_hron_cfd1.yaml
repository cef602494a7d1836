# Turek & Hron (2006) CFD1: steady flow past the cylinder with the bar held rigid (fluid only).
# Reference (../shared/reference/benchmarks.md): drag 14.29 N/m, lift 1.119 N/m on cylinder + bar.
name: turek_hron_cfd1
description: Turek-Hron CFD1, steady, Re = 20, rigid flag
mesh:
  builder: turek_hron
  refinement: 0
fluid:
  density: 1000.0          # kg/m^3
  viscosity: 1.0           # Pa s  (nu = 1e-3 m^2/s)
  boundary_conditions:
    - kind: velocity       # parabolic inflow, mean U = 0.2 m/s: 1.5 U y (H - y) / (H/2)^2
      boundaries: [inlet]
      value: ["1.5 * 0.2 * y * (0.41 - y) / 0.205**2", 0.0]
    - kind: no_slip        # walls, cylinder and the rigid flag
      boundaries: [walls, cylinder, flag_interface]
    # outlet: do-nothing (traction-free) by default
time:
  mode: steady
output:
  fields: [velocity, pressure]
  quantities:
    - {kind: fluid_force, name: drag, component: x, boundaries: [cylinder, flag_interface]}
    - {kind: fluid_force, name: lift, component: y, boundaries: [cylinder, flag_interface]}
