"""Pure UFL weak forms (installed as ``mitral_fsi.forms``).

Functions of UFL objects only: no meshes, no function spaces, no I/O. Each takes its measures and
coefficients as arguments, so the same residual serves a single-physics scene integrated on its own
sub-mesh and the monolithic FSI system integrated on the parent mesh with ``entity_maps``.
"""
