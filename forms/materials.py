"""Solid constitutive laws: small frozen dataclasses behind one Protocol.

A material maps the Green-Lagrange strain E to the second Piola-Kirchhoff stress S. Parameters are UFL
expressions (constants or coefficients), so the same material serves any mesh.
"""
from dataclasses import dataclass
from typing import Any, Protocol

import ufl


class HyperelasticMaterial(Protocol):
    def second_piola_kirchhoff(self, E: Any) -> Any:
        """S(E)."""
        ...


@dataclass(frozen=True)
class SaintVenantKirchhoff:
    """S = lambda tr(E) I + 2 mu E: linear elasticity made frame-indifferent for large deformation.

    ``lame_lambda`` is the plane-strain first Lame parameter E nu / ((1 + nu)(1 - 2 nu)). Plane strain keeps
    an out-of-plane stress: S_zz = lambda tr(E) (E_zz = 0), and the Cauchy sigma_zz = S_zz / det F (F_zz = 1)."""

    lame_lambda: Any
    shear_modulus: Any

    def second_piola_kirchhoff(self, E):
        return self.lame_lambda * ufl.tr(E) * ufl.Identity(E.ufl_shape[0]) + 2.0 * self.shear_modulus * E
