# Hertz line contact, plane strain: an elastic half cylinder (R = 1 m) pressed onto an elastic block.
# The flat top of the half cylinder is pushed down by 0.02 m (ux = 0 there, which also removes the rigid
# modes that frictionless contact leaves free); the block's bottom is clamped. The load P per unit length is
# the contact force (= the reaction at the top). Hertz (../shared/reference/benchmarks.md):
#   1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2,  b = 2 sqrt(P R / (pi E*)),  p0 = 2 P / (pi b).
# Small strain: b/R ~ 0.1. St. Venant-Kirchhoff with P1 displacement (contact needs linear facets).
name: hertz_cylinder_plane
description: Hertz line contact, elastic half cylinder on an elastic block (plane strain)
mesh:
  builder: hertz
  refinement: 0
  parameters:
    lower_body: block
    radius_upper: 1.0
    block_half_width: 1.5
    block_height: 1.5
    size_contact: 0.0125       # b ~ 0.11: ~9 elements over the half width at refinement 0
    size_far: 0.2
solid:
  displacement_degree: 1
  materials:
    - {kind: saint_venant_kirchhoff, domain: upper, density: 1000.0, youngs_modulus: 1.0e6, poisson_ratio: 0.3}
    - {kind: saint_venant_kirchhoff, domain: lower, density: 1000.0, youngs_modulus: 2.0e6, poisson_ratio: 0.3}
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
