"""Incompressible Newtonian fluid: the Navier-Stokes residual for Taylor-Hood (P2-P1) elements.

Written in the fixed (Eulerian) frame; the convective velocity is an argument, so the ALE form later passes
``u - w_dot`` (fluid velocity relative to the mesh) without touching this module's structure.
"""
import ufl


def strain_rate(u):
    """sym(grad u)."""
    return ufl.sym(ufl.grad(u))


def cauchy_stress(u, p, mu):
    """The full Newtonian stress sigma = -p I + 2 mu sym(grad u) (not the Laplace form: the traction on
    boundaries and interfaces must be the physical one)."""
    return -p * ufl.Identity(len(u)) + 2.0 * mu * strain_rate(u)


def momentum_residual(u, p, v, rho, mu, dx, velocity_rate=None, convective_velocity=None, body_force=None):
    """Weak momentum balance tested with v, without boundary terms:

        int rho (du/dt + grad(u) c) . v + sigma(u, p) : sym(grad v) - rho f . v  dx,

    with c the convective velocity (u itself when None). ``velocity_rate`` is the time-discrete du/dt (None:
    steady). Kept apart from the continuity equation because the fluid force on a body is this residual
    evaluated with a test function that is a unit vector on the body."""
    c = u if convective_velocity is None else convective_velocity
    residual = rho * ufl.inner(ufl.grad(u) * c, v) * dx + ufl.inner(cauchy_stress(u, p, mu), strain_rate(v)) * dx
    if velocity_rate is not None:
        residual += rho * ufl.inner(velocity_rate, v) * dx
    if body_force is not None:
        residual -= rho * ufl.inner(body_force, v) * dx
    return residual


def continuity_residual(u, q, dx):
    """-int q div u dx (sign chosen so the linearised system is symmetric in its saddle-point block)."""
    return -q * ufl.div(u) * dx


def pressure_traction(pressure, v, n, ds):
    """The work of a normal traction -p n on a boundary (move to the residual with a minus sign):
    a prescribed pressure at an inlet or outlet in the do-nothing sense of the full stress."""
    return -pressure * ufl.inner(n, v) * ds
