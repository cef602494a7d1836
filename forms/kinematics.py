"""Continuum kinematics of a displacement field (reference configuration)."""
import ufl


def deformation_gradient(d):
    """F = I + grad d."""
    return ufl.Identity(len(d)) + ufl.grad(d)


def green_lagrange_strain(F):
    """E = (F^T F - I) / 2."""
    return 0.5 * (F.T * F - ufl.Identity(F.ufl_shape[0]))


def cauchy_from_second_piola(F, S):
    """sigma = F S F^T / det F."""
    return F * S * F.T / ufl.det(F)
