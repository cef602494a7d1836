# The seed model (Espino, Shepherd & Hukins): the 2D mitral valve closed in systole, monolithic ALE FSI.
# Parameters: the paper's Table 1 and section 2.3. Geometry: meshes/mitral_2d.py (adult anatomy, sources there).
# Leaflet-leaflet contact (the paper's contact boundaries) is inside the monolithic FSI system: frictionless
# node-to-segment on the P2 displacement (mitral_fsi/contact.py), augmented Lagrangian. Measured at refinement 0
# (11233 dofs, 60 steps): it reaches t = 0.3 s with no retry in 33 s on 1 core (25 s on 2 ranks); 3.5 Newton
# iterations and 0.30 s per step before contact, 10.7 Newton iterations (3.9 Uzawa passes) and 0.90 s per step
# with contact. Contact engages at t = 0.195 s; contact pressure max 0 / 7.34 kPa / 16.6 kPa at 0.1 / 0.2 / 0.3 s
# (seed, Table 3: 8.22 / 13.3 / 17.4 kPa), at 0.3 s contact width 0.77 mm, force 9.7 N/m, penetration < 3e-11 m.
# At t = 0.3 s: von Mises max 525 kPa, sigma_x max 618 kPa, eps_x max 0.165, speed max 2.08 m/s, traction
# multipliers +-1.8e4 Pa (seed, Tables 3-4: 521 kPa, 583 kPa, 0.194, 2.39 m/s, +-1.76e4 Pa); the contact barely
# moves the leaflet peaks (without contact: 524 kPa, 617 kPa). 1 and 2 ranks agree to ~1e-11. Refinement 1
# (31179 dofs, 2 ranks, 72 s, no retry): contact from t = 0.19 s, pressure max 4.85 kPa at 0.2 s and 16.3 kPa at
# 0.3 s, width 0.80 mm, force 9.9 N/m (the value at 0.3 s moves by 2%, the one at 0.2 s, just after first
# contact, by a third); von Mises max 734 kPa (the leaflet stress peak is not mesh-converged). The apex pressure
# inlet needs the backflow term (it is on by default for pressure boundaries): without it the flow blows up at
# the apex at t = 0.234 s; without streamline diffusion the run stops at t = 0.06 s.
# Radial strain (band means, output.quantities below) at 0.3 s, annulus band / coaptation band (8): posterior
# 0.0502 / 0.0582, anterior 0.0213 / 0.0247 at refinement 0; 0.0506 / 0.0581 (posterior) at refinement 2: these
# converge where the peaks do not; radial stress ~138 kPa along both leaflets (a membrane tension). Behind the
# posterior leaflet a downward stream along the wall appears from t = 0.25 s (backward / forward flux through
# the cut 0.32 at 0.3 s; 0.076 and 0.071 at refinements 1 and 2, onset 0.225-0.275 s).
name: mitral_systole
description: mitral valve in systole, apex pressure and aortic outflow ramps, monolithic ALE FSI
mesh:
  builder: mitral_2d
  refinement: 0                 # ~1300 triangles, close to the seed's 1150 (Table 2)
  parameters:
    # the void between the contact faces: 2 um instead of the builder's 50 um. Measured: the coaptation faces
    # first move apart (by ~3.5 um up to t = 0.155 s), then close by only ~5.5 um until 0.3 s (the tips are
    # clamped): across 50 um they never touch (min gap 6.5 um at 0.3 s), across 2 um contact engages at 0.19 s
    contact_gap: 2.0e-6
fluid:
  density: 1060.0               # kg/m^3, blood (Table 1)
  viscosity: 5.0e-3             # Pa s, blood as a Newtonian fluid (Table 1)
  stabilization:                # the seed's anisotropic streamline diffusion: cell Reynolds numbers ~ 100s
    kind: streamline_diffusion
    tuning: 0.25
  boundary_conditions:
    - kind: pressure            # apex: P = 16 kPa t / T + 100 Pa, T = 0.3 s (equation 1)
      boundaries: [apex_inlet]
      value: 1.0
      time_function: {kind: linear_ramp, a: 16000.0, T: 0.3, b: 100.0}
    - kind: velocity            # aortic outflow v = 1.5 m/s t / T along +y (equation 2)
      boundaries: [aortic_outlet]
      value: [0.0, 1.0]
      time_function: {kind: linear_ramp, a: 1.5, T: 0.3, b: 0.0}
    - kind: no_slip             # listed last: the outlet's corner nodes on the wall are no-slip
      boundaries: [ventricle_wall, coaptation_seal, tip_anterior, tip_posterior]
solid:
  materials:
    - {kind: saint_venant_kirchhoff, domain: anterior_leaflet, density: 1060.0, youngs_modulus: 5.0e6, poisson_ratio: 0.33}
    - {kind: saint_venant_kirchhoff, domain: posterior_leaflet, density: 1060.0, youngs_modulus: 2.0e6, poisson_ratio: 0.33}
  boundary_conditions:
    - kind: clamped             # annular edges and leaflet tips (marginal chordae) restrained (section 2.3)
      boundaries: [annulus_anterior, annulus_posterior, tip_anterior, tip_posterior]
ale:
  kind: harmonic
  stiffening: inverse_cell_area
coupling:
  interfaces: [fsi_anterior, fsi_posterior]
time:
  mode: transient
  scheme: bdf2
  dt: 0.005                     # s
  end: 0.3                      # s (T)
output:
  quantities:
    # the radial (annulus-to-free-edge) Green strain and Cauchy stress, through-thickness means in 10 bands
    # from the annulus (0) to the tip (9): mesh-converged where the clamped corners' peaks are not
    - {kind: radial_profile, name: anterior_radial, domain: anterior_leaflet, base: [annulus_anterior],
       free_edge: [tip_anterior]}
    - {kind: radial_profile, name: posterior_radial, domain: posterior_leaflet, base: [annulus_posterior],
       free_edge: [tip_posterior]}
    # the flow behind the posterior leaflet (the seed's recirculation, Figure 2): a cut across the ventricle
    # 4.7 mm below the tips, from the posterior wall (x = -26.52 mm there) to the valve's centre line; forward
    # is up, towards the leaflet
    - {kind: line_flux, name: posterior_pocket_flux, start: [-0.0265, -0.016], end: [-0.013, -0.016]}
  report: true                  # figures (seed's Figures 2, 3) and report.md (Tables 3-4 next to the seed's)
  fields: [velocity, pressure, displacement, mesh_displacement, multipliers, von_mises, sigma_x, sigma_y, sigma_z,
           sigma_xy, eps_x, eps_y, eps_xy, speed, vorticity, cell_reynolds, contact_pressure]
contact:
  # slave: the posterior leaflet's face (the softer body, E = 2 MPa against 5 MPa; the two faces are meshed
  # alike): one-pass node-to-segment keeps the slave's nodes out of the master, so the slave is the body whose
  # nodes would otherwise sink deeper
  pairs:
    - {slave: contact_posterior, master: contact_anterior}
  search_radius: 5.0e-4         # m: 10x the 50 um void, half the leaflet thickness
  method: augmented_lagrangian
  penalty: 10.0                 # eps = 10 E_min / h: 3-4 Uzawa passes a step (penalty 1: 9-11, same pressures)
