"""Elastic solids on their sub-mesh: total-Lagrangian displacement, one material per cell-tagged domain.

Transient scenes use the displacement with BDF velocities (no velocity unknown): the velocity is
v = bdf.rate(d) and the acceleration a = bdf.rate(v) with the stored velocities of earlier steps, so a
static scene and a dynamic one have the same single field.
"""
from __future__ import annotations

import numpy as np
import basix.ufl
import ufl
from petsc4py import PETSc
from dolfinx import fem

from mitral_fsi.forms.materials import SaintVenantKirchhoff
from mitral_fsi.forms.solid import dead_traction, solid_residual
from ..boundary_data import ScaledProfile
from ..config import Clamped, ConstantInTime, PrescribedDisplacement, Scene, SurfaceTraction
from ..domain import SubDomain
from ..integration import Integration
from ..time_integration import BDF


class SolidPhysics:
    name = "solid"
    output_fields = ("displacement",)

    def __init__(self, scene: Scene, domain: SubDomain, integration: Integration, integrator: BDF | None):
        config = scene.solid
        self.domain = domain
        msh = domain.mesh
        self.V = fem.functionspace(msh, basix.ufl.element("Lagrange", msh.basix_cell(), config.displacement_degree,
                                                          shape=(2,)))
        self.displacement = fem.Function(self.V, name="displacement")
        self.unknowns = [self.displacement]
        d, eta = self.displacement, ufl.TestFunction(self.V)
        self.dx, self.ds = integration.dx, integration.ds
        self._gravity = np.array(config.gravity, dtype=float)
        self.gravity = fem.Constant(integration.mesh, PETSc.ScalarType((0.0, 0.0)))

        self.integrator = integrator
        self.displacement_history = [fem.Function(self.V) for _ in range(2)] if integrator else []
        self.velocity_history = [fem.Function(self.V) for _ in range(2)] if integrator else []
        self.velocity = fem.Function(self.V, name="solid_velocity")  # of the last accepted step
        acceleration = None
        # the velocity of the solid as a UFL expression of d (zero in a static scene): the FSI coupling
        # constrains the fluid velocity on the interface to it
        self.velocity_expression = ufl.as_vector((0.0, 0.0))
        if integrator:
            self.velocity_expression = integrator.rate(d, self.displacement_history)
            acceleration = integrator.rate(self.velocity_expression, self.velocity_history)

        residual = 0
        self.materials = {}
        for material in config.materials:
            constant = lambda value: fem.Constant(integration.mesh, PETSc.ScalarType(value))  # noqa: E731
            law = SaintVenantKirchhoff(constant(material.lame_lambda), constant(material.shear_modulus))
            rho = constant(material.density)
            self.materials[material.domain] = (law, rho)
            residual += solid_residual(d, eta, law, rho, self.dx(domain.cell_ids[material.domain]),
                                       acceleration=acceleration, body_acceleration=self.gravity)
        self.loads: list[ScaledProfile] = []
        self.bcs: list[fem.DirichletBC] = []
        for i, bc in enumerate(config.boundary_conditions):
            name = f"solid.boundary_conditions[{i}]"
            if isinstance(bc, (Clamped, PrescribedDisplacement)):
                value, time_function = ((0.0, 0.0), ConstantInTime()) if isinstance(bc, Clamped) \
                    else (bc.value, bc.time_function)
                data = ScaledProfile(self.V, value, time_function, name=name)
                dofs = fem.locate_dofs_topological(self.V, msh.topology.dim - 1, domain.facets(bc.boundaries))
                self.bcs.append(fem.dirichletbc(data.function, dofs))
            elif isinstance(bc, SurfaceTraction):
                data = ScaledProfile(self.V, bc.value, bc.time_function, name=name)
                ids = tuple(domain.facet_ids[b] for b in bc.boundaries)
                residual -= dead_traction(data.function, eta, self.ds(ids))
            self.loads.append(data)
        self.residuals = [residual]

    # -- time stepping -----------------------------------------------------------------------------------
    def update_loads(self, t: float, load_factor: float) -> None:
        self.gravity.value = load_factor * self._gravity
        for load in self.loads:
            load.update(t, load_factor)

    def _stored(self) -> list[fem.Function]:
        return self.unknowns + self.displacement_history + self.velocity_history + [self.velocity]

    def state(self) -> list[np.ndarray]:
        return [f.x.array.copy() for f in self._stored()]

    def restore(self, arrays: list[np.ndarray]) -> None:
        for f, a in zip(self._stored(), arrays):
            f.x.array[:] = a

    def accept_step(self) -> None:
        """Store the BDF velocity of the step just solved, then shift the histories (before the
        integrator's own accept, which changes the coefficients)."""
        if not self.integrator:
            return
        d_hist = [h.x.array for h in self.displacement_history]
        self.velocity.x.array[:] = self.integrator.rate_of_arrays(self.displacement.x.array, d_hist)
        for history, current in ((self.displacement_history, self.displacement), (self.velocity_history, self.velocity)):
            history[1].x.array[:] = history[0].x.array
            history[0].x.array[:] = current.x.array

    def start_from_current_state(self) -> None:
        for h in self.displacement_history:
            h.x.array[:] = self.displacement.x.array

    # -- outputs -----------------------------------------------------------------------------------------
    def dofs(self) -> dict[str, int]:
        return {"displacement": self.V.dofmap.index_map.size_global * self.V.dofmap.index_map_bs}

    def field(self, name: str) -> fem.Function:
        return {"displacement": self.displacement}[name]
