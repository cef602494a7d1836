# Hertz line contact, plane strain: two elastic cylinders of different radii (R1 = 1 m above, R2 = 2 m below)
# and moduli, each modelled as a half cylinder: the upper one pushed down at its flat top by 0.02 m (ux = 0),
# the lower one clamped at its flat bottom. 1/R = 1/R1 + 1/R2, 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2,
# b = 2 sqrt(P R / (pi E*)), p0 = 2 P / (pi b) (../shared/reference/benchmarks.md); P = the contact force.
name: hertz_two_cylinders
description: Hertz line contact, two elastic half cylinders of different radii and moduli (plane strain)
mesh:
  builder: hertz
  refinement: 0
  parameters:
    lower_body: cylinder
    radius_lower: 2.0
    radius_upper: 1.0
    size_contact: 0.0125       # b ~ 0.11: ~9 elements over the half width at refinement 0
    size_far: 0.2
solid:
  displacement_degree: 1
  materials:
    - {kind: saint_venant_kirchhoff, domain: upper, density: 1000.0, youngs_modulus: 1.0e6, poisson_ratio: 0.3}
    - {kind: saint_venant_kirchhoff, domain: lower, density: 1000.0, youngs_modulus: 3.0e6, poisson_ratio: 0.25}
  boundary_conditions:
    - {kind: displacement, boundaries: [top], value: [0.0, -0.02]}
    - {kind: clamped, boundaries: [bottom]}
contact:
  pairs:
    - {slave: contact_upper, master: contact_lower}
  method: augmented_lagrangian
  penalty: 1.0                 # eps = 1 * E_min / h
  search_radius: 0.1           # m
  al_tolerance: 1.0e-3
time:
  mode: steady
  load_steps: 1
petsc:
  snes_linesearch_type: bt     # stiff penalties from a zero state need backtracking (pitfalls, contact 4)
output:
  fields: [displacement, contact_pressure]
