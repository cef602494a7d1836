# Turek & Hron (2006) FSI2: the elastic bar behind the cylinder in a channel flow of mean velocity U = 1 m/s,
# a heavy (rho_s / rho_f = 10), soft bar: a large-amplitude self-sustained oscillation. Transient monolithic
# ALE FSI (Lagrange-multiplier coupling), the inflow raised by the benchmark's cosine ramp over 0 < t < 2 s.
# Published (Turek & Hron 2006, finest level; mean +- amplitude [frequency] over the periodic state,
# mean = (max + min) / 2, amplitude = (max - min) / 2 over the last period):
#   ux(A) = -1.4580e-2 +- 1.2440e-2 m   [3.8 Hz]
#   uy(A) =  1.2300e-3 +- 8.0600e-2 m   [2.0 Hz]
#   drag  =  2.0850e+2 +- 7.3750e+1 N/m [3.8 Hz]
#   lift  =  8.0000e-1 +- 2.6550e+2 N/m [2.0 Hz]
# benchmarks/turek_hron_fsi2.py runs this scene and prints these against the computed values.
name: turek_hron_fsi2
description: Turek-Hron FSI2, transient monolithic ALE FSI with Lagrange-multiplier coupling
mesh:
  builder: turek_hron
  refinement: 0
fluid:
  density: 1000.0          # kg/m^3
  viscosity: 1.0           # Pa s  (nu = 1e-3 m^2/s)
  boundary_conditions:
    - kind: velocity       # parabolic inflow, mean U = 1 m/s: 1.5 U y (H - y) / (H/2)^2, times (1 - cos(pi t / 2)) / 2 for t < 2
      boundaries: [inlet]
      value: ["1.5 * 1.0 * y * (0.41 - y) / 0.205**2", 0.0]
      time_function: {kind: cosine_ramp, T: 2.0}
    - kind: no_slip
      boundaries: [walls, cylinder]
solid:
  materials:
    - kind: saint_venant_kirchhoff
      domain: flag
      density: 10000.0         # kg/m^3 (rho_s / rho_f = 10)
      youngs_modulus: 1.4e6    # Pa: E = 2 mu (1 + nu) with mu_s = 0.5e6 Pa, nu = 0.4
      poisson_ratio: 0.4
  boundary_conditions:
    - kind: clamped
      boundaries: [flag_clamp]
ale:
  kind: harmonic
  stiffening: inverse_cell_area
coupling:
  interfaces: [flag_interface]
time:
  mode: transient
  scheme: bdf2
  dt: 0.002                # s: a typical choice for FSI2 (~130 steps per period of the 3.8 Hz drag/ux signal);
                           # not prescribed by the benchmark
  end: 15.0                # s: the oscillation is periodic well before; the table is taken over the last period
output:
  fields: [velocity, pressure, displacement, mesh_displacement, multipliers]
  every: 10                # fields every 10 steps (0.02 s); quantities.csv has every step
  quantities:
    - {kind: fluid_force, name: drag, component: x, boundaries: [cylinder, flag_interface]}
    - {kind: fluid_force, name: lift, component: y, boundaries: [cylinder, flag_interface]}
    - {kind: point_value, name: ux_A, field: displacement, component: x, point: [0.6, 0.2]}
    - {kind: point_value, name: uy_A, field: displacement, component: y, point: [0.6, 0.2]}
