"""Quantities of interest, evaluated after every accepted step and written to the CSV.

Every evaluator gives the same number on any rank count: scalars are summed over ranks, point values are
taken from the lowest rank that owns a cell containing the point.
"""
from __future__ import annotations

from mpi4py import MPI

import numpy as np
import ufl
from dolfinx import fem, geometry

from .config import FluidForce, PointValue, Scene
from .schema import ConfigError

_COMPONENT = {"x": 0, "y": 1, "scalar": 0}


class FluidForceEvaluator:
    """Force of the fluid on a body, two ways.

    consistent: F_i = -R_momentum(u, p; psi_i), psi_i = e_i at the velocity dofs on the body and zero at all
        other dofs. Where the discrete equations hold, this is the exact discrete reaction of the no-slip
        constraint: the force the discrete fluid puts on the body (super-convergent, the one to test).
    surface: F_i = -int sigma(u, p) n . e_i ds over the body (n the fluid's outward normal): biased on
        moderate meshes by the P1 gradients on the boundary; reported for comparison.
    """

    def __init__(self, quantity: FluidForce, fluid, entity_maps=None, coupling=None):
        comm = fluid.domain.mesh.comm
        self.comm = comm
        self.names = (quantity.name, f"{quantity.name}_surface")
        i = _COMPONENT[quantity.component]
        facets = fluid.domain.facets(quantity.boundaries)
        body_dofs = fem.locate_dofs_topological(fluid.V, 1, facets)
        psi = fem.Function(fluid.V)
        values = psi.x.array.reshape(-1, 2)
        values[body_dofs, i] = 1.0
        # A body touching another Dirichlet boundary: the test function vanishes there. (Called on every
        # rank for every boundary, also with no local facets: locate_dofs_topological is collective.)
        for f in fluid.dirichlet_facets:
            values[fem.locate_dofs_topological(fluid.V, 1, np.setdiff1d(f, facets)), :] = 0.0
        psi.x.scatter_forward()
        test = ufl.TestFunction(fluid.V)
        self._consistent = fem.form(-ufl.replace(fluid.momentum, {test: psi}), entity_maps=entity_maps)
        # the surface integral: boundaries of the fluid mesh by ds, FSI interfaces (interior facets of the
        # parent mesh in a coupled scene) by the coupling's oriented dS, fluid side
        interfaces = set(coupling.names) if coupling else set()
        e_i = ufl.unit_vector(i, 2)
        traction = ufl.inner(fluid.stress() * fluid.normal, e_i)
        ids = tuple(fluid.domain.facet_ids[b] for b in quantity.boundaries if b not in interfaces)
        surface = -traction * fluid.ds(ids) if ids else 0
        if interfaces & set(quantity.boundaries):
            if not interfaces <= set(quantity.boundaries):
                raise ConfigError("output.quantities", f"force {quantity.name!r}: name all coupling interfaces "
                                  f"{sorted(interfaces)} or none of them")
            surface = surface - traction(coupling.FLUID_SIDE) * coupling.dS
        self._surface = fem.form(surface, entity_maps=entity_maps)

    def __call__(self) -> dict[str, float]:
        values = [self.comm.allreduce(fem.assemble_scalar(f), op=MPI.SUM) for f in (self._consistent, self._surface)]
        return dict(zip(self.names, values))


class PointValueEvaluator:
    def __init__(self, quantity: PointValue, function: fem.Function, path: str):
        self.names = (quantity.name,)
        self.function = function
        msh = function.function_space.mesh
        self.comm = msh.comm
        self.component = _COMPONENT[quantity.component]
        point = np.array([[quantity.point[0], quantity.point[1], 0.0]])
        tree = geometry.bb_tree(msh, msh.topology.dim)
        candidates = geometry.compute_collisions_points(tree, point)
        cells = geometry.compute_colliding_cells(msh, candidates, point).links(0)
        owned = cells[cells < msh.topology.index_map(msh.topology.dim).size_local]
        rank = self.comm.rank if len(owned) else self.comm.size
        self.owner = self.comm.allreduce(rank, op=MPI.MIN)
        if self.owner == self.comm.size:
            raise ConfigError(f"{path}.point", f"{list(quantity.point)} is outside the {quantity.field} domain")
        self.point, self.cell = point, (owned[:1] if len(owned) else None)

    def __call__(self) -> dict[str, float]:
        value = None
        if self.comm.rank == self.owner:
            value = float(self.function.eval(self.point, self.cell)[self.component])
        return {self.names[0]: self.comm.bcast(value, root=self.owner)}


def build_evaluators(scene: Scene, physics_by_name: dict, integration, coupling=None) -> list:
    evaluators = []
    entity_maps = integration.entity_maps or None
    for i, q in enumerate(scene.output.quantities):
        if isinstance(q, FluidForce):
            evaluators.append(FluidForceEvaluator(q, physics_by_name["fluid"], entity_maps, coupling))
        elif isinstance(q, PointValue):
            owner = physics_by_name[{"velocity": "fluid", "pressure": "fluid", "displacement": "solid",
                                     "mesh_displacement": "ale"}[q.field]]
            evaluators.append(PointValueEvaluator(q, owner.field(q.field), f"output.quantities[{i}]"))
    return evaluators
