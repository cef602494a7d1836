"""Mesh motion of the fluid domain (ALE): the interface displacement extended into the fluid mesh.

The stiffness is a coefficient of the reference configuration (e.g. 1 / cell area): small cells, which sit
where the mesh is graded towards the structure, are stiffer and move almost rigidly with it, so the
distortion goes to the large cells far away (Jacobian-based stiffening, after Stein, Tezduyar & Benney).
"""
import ufl


def harmonic_extension_residual(w, z, stiffness, dx):
    """int k grad w : grad z dX (a Laplace equation per displacement component)."""
    return stiffness * ufl.inner(ufl.grad(w), ufl.grad(z)) * dx


def elastic_extension_residual(w, z, stiffness, poisson_ratio, dx):
    """Linear elasticity of a pseudo-solid with Young's modulus k and Poisson ratio nu (plane strain)."""
    nu = poisson_ratio
    lame_lambda = stiffness * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    shear = stiffness / (2.0 * (1.0 + nu))
    eps = ufl.sym(ufl.grad(w))
    stress = lame_lambda * ufl.tr(eps) * ufl.Identity(len(w)) + 2.0 * shear * eps
    return ufl.inner(stress, ufl.sym(ufl.grad(z))) * dx
