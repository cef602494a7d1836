"""Monolithic ALE FSI with Lagrange-multiplier coupling: Turek-Hron FSI1 against the published values,
consistency of the multiplier with the fluid and solid residuals, rest under zero load, geometric
conservation and mesh-motion invariance on a moving mesh, rank independence."""
import numpy as np
import pytest
import ufl
from mpi4py import MPI
from dolfinx import fem

from conftest import run_scene
from mitral_fsi.simulation import SimulationError

COARSE_CHANNEL = "mesh.parameters={size_far: 0.08, size_cylinder: 0.01, size_flag: 0.008}"
FSI1 = {"ux_A": 2.2700e-5, "uy_A": 8.2090e-4, "drag": 14.295, "lift": 0.7638}
FSI1_TOLERANCE = {"ux_A": 0.10, "uy_A": 0.03, "drag": 0.01, "lift": 0.05}


def relative_error(value, reference):
    return abs(value - reference) / abs(reference)


def global_sum(form, simulation):
    compiled = fem.form(form, entity_maps=simulation.integration.entity_maps)
    return MPI.COMM_WORLD.allreduce(fem.assemble_scalar(compiled), op=MPI.SUM)


def unit_vectors_on(space, domain, on, off):
    """psi_i = e_i at the dofs on the facets named ``on``, zero elsewhere and at the dofs on ``off``."""
    dofs = fem.locate_dofs_topological(space, 1, domain.facets(on))
    excluded = fem.locate_dofs_topological(space, 1, domain.facets(off))
    vectors = []
    for i in range(2):
        psi = fem.Function(space)
        values = psi.x.array.reshape(-1, 2)
        values[dofs, i] = 1.0
        values[excluded, :] = 0.0
        psi.x.scatter_forward()
        vectors.append(psi)
    return vectors


@pytest.fixture(scope="module")
def fsi1():
    return run_scene("turek_hron_fsi1")


@pytest.fixture(scope="module")
def fsi1_coarse():
    return run_scene("turek_hron_fsi1", [COARSE_CHANNEL])


def test_fsi1_matches_the_benchmark(fsi1):
    q = fsi1.records[-1].quantities
    for name, reference in FSI1.items():
        assert relative_error(q[name], reference) < FSI1_TOLERANCE[name], (name, q[name], reference)


def test_fsi1_assembles_fluid_mesh_solid_and_multipliers(fsi1):
    names = [u.name for u in fsi1.solver.unknowns]
    assert names == ["velocity", "pressure", "mesh_displacement", "displacement", "traction_multiplier",
                     "mesh_multiplier"]
    q = fsi1.records[-1].quantities
    assert 0.9 < q["min_mesh_jacobian"] < 1.0  # the mesh moved, and stayed far from inversion


def test_multiplier_is_the_fluid_force_on_the_solid_and_the_solid_sees_it_opposite(fsi1_coarse):
    """int lam . psi = -R_fluid(psi) (to 1e-6), the solid's internal force balances the same int lam . psi
    (its residual including -lam vanishes), and the sigma.n surface integral agrees within its
    discretisation error on this coarse mesh (measured 1.6%: stated bound 3%)."""
    sim = fsi1_coarse
    fluid, solid, coupling = sim.by_name["fluid"], sim.by_name["solid"], sim.coupling
    lam, dS, F, S = coupling.velocity_multiplier, coupling.dS, "+", "-"
    psi_fluid = unit_vectors_on(fluid.V, fluid.domain, ("flag_interface",), ("walls", "cylinder", "inlet"))
    psi_solid = unit_vectors_on(solid.V, solid.domain, ("flag_interface",), ("flag_clamp",))
    v, eta = ufl.TestFunction(fluid.V), ufl.TestFunction(solid.V)
    normal = ufl.FacetNormal(sim.parent.mesh)
    for i in range(2):
        from_multiplier = global_sum(ufl.inner(lam(F), psi_fluid[i](F)) * dS, sim)
        from_fluid_residual = global_sum(-ufl.replace(fluid.momentum, {v: psi_fluid[i]}), sim)
        assert abs(from_multiplier - from_fluid_residual) <= 1e-6 * abs(from_multiplier)
        on_solid = global_sum(ufl.inner(lam(F), psi_solid[i](S)) * dS, sim)
        assert on_solid == pytest.approx(from_multiplier, rel=1e-12)
        solid_balance = global_sum(ufl.replace(solid.residuals[0], {eta: psi_solid[i]}), sim)
        assert abs(solid_balance) <= 1e-8 * abs(on_solid)
        total = global_sum(ufl.inner(lam(F), ufl.unit_vector(i, 2)) * dS, sim)
        surface = global_sum(-ufl.inner((fluid.stress() * normal)(F), ufl.unit_vector(i, 2)) * dS, sim)
        assert relative_error(surface, total) < 0.03, (i, surface, total)


def test_fsi_without_load_stays_at_rest():
    sim = run_scene("turek_hron_fsi1", [COARSE_CHANNEL, "fluid.boundary_conditions.0.value=[0, 0]",
                                        "time.mode=transient", "time.dt=0.1", "time.end=0.3"])
    assert len(sim.records) == 3
    for unknown in sim.solver.unknowns:
        largest = MPI.COMM_WORLD.allreduce(float(np.max(np.abs(unknown.x.array), initial=0.0)), op=MPI.MAX)
        assert largest < 1e-12, unknown.name


def test_transient_fsi_keeps_the_interface_constraints():
    """Fluid velocity = BDF velocity of the solid and mesh = solid displacement on the interface, every step."""
    sim = run_scene("turek_hron_fsi1", [COARSE_CHANNEL, "time.mode=transient", "time.dt=0.05", "time.end=0.15"])
    fluid, solid, coupling, motion = sim.by_name["fluid"], sim.by_name["solid"], sim.coupling, sim.mesh_motion
    F, S = "+", "-"
    # the velocity of the last step: solid.velocity holds it after the step was accepted
    mismatch = fluid.velocity(F) - solid.velocity(S)
    gap = global_sum(ufl.inner(mismatch, mismatch) * coupling.dS, sim) ** 0.5
    scale = global_sum(ufl.inner(fluid.velocity(F), fluid.velocity(F)) * coupling.dS, sim) ** 0.5
    assert scale > 1e-4 and gap <= 1e-8 * scale
    offset = motion.displacement(F) - solid.displacement(S)
    assert global_sum(ufl.inner(offset, offset) * coupling.dS, sim) ** 0.5 <= 1e-12


def _moving_mesh_scene(scheme):
    """Uniform flow (1, 0) in the channel, the cylinder and flag boundary moving up and down (the mesh
    follows by the harmonic extension): the flow must stay uniform and the pressure zero. The exactness is the
    discretisation's, so Newton is run to a residual 1e-13 of the first (not the default 1e-10, which a chord
    iteration with a kept factorization stops just below, leaving pressures of ~1e-8 Pa)."""
    uniform = "[1.0, 0.0]"
    return [COARSE_CHANNEL, "time.mode=transient", "time.dt=0.05", "time.end=0.4", f"time.scheme={scheme}",
            f"fluid.boundary_conditions=[{{kind: velocity, boundaries: [inlet, walls, cylinder, flag_interface], "
            f"value: {uniform}}}]",
            "ale={kind: harmonic, boundary_conditions: [{kind: displacement, boundaries: [cylinder, flag_interface], "
            "value: [0.0, 0.02], time_function: {kind: table, times: [0, 0.2, 0.4], values: [0, 1, -0.5]}}]}",
            "output.quantities=[]", "output.fields=[]", "petsc.snes_rtol=1e-13"]


@pytest.mark.parametrize("scheme", ["bdf1", "bdf2"])
def test_uniform_flow_stays_uniform_on_a_moving_mesh(scheme):
    sim = run_scene("turek_hron_cfd1", _moving_mesh_scene(scheme))
    fluid = sim.by_name["fluid"]
    moved = MPI.COMM_WORLD.allreduce(float(np.max(np.abs(sim.mesh_motion.displacement.x.array), initial=0)), op=MPI.MAX)
    assert moved == pytest.approx(0.01, rel=1e-12)  # the boundary moved by -0.5 x 0.02 at t = 0.4
    u = fluid.velocity.x.array.reshape(-1, 2)
    error_u = MPI.COMM_WORLD.allreduce(float(np.max(np.abs(u - [1.0, 0.0]), initial=0)), op=MPI.MAX)
    error_p = MPI.COMM_WORLD.allreduce(float(np.max(np.abs(fluid.pressure.x.array), initial=0)), op=MPI.MAX)
    assert error_u < 1e-10 and error_p < 1e-8, (error_u, error_p)


def test_flow_does_not_feel_a_mesh_that_slides_along_the_walls():
    """CFD1's start-up flow twice: on the fixed mesh, and with the wall nodes sliding along the walls (the
    domain is the same, the interior mesh moves at up to 0.1 m/s, half the mean flow speed). The drag
    histories agree to within the mesh-dependence of the discretisation: measured 6.6e-4 of the steady
    drag with min det(I + grad w) = 0.64, bound 5e-3; with the mesh velocity's sign flipped in the
    convective term the difference is 1.8e-2, so the bound tells a right ALE form from a wrong one."""
    transient = [COARSE_CHANNEL, "time.mode=transient", "time.dt=0.1", "time.end=3.0"]
    fixed = run_scene("turek_hron_cfd1", transient).records
    sliding = ("ale={kind: harmonic, boundary_conditions: [{kind: displacement, boundaries: [walls], "
               "value: ['0.1 * x * (2.5 - x) / 1.5625', 0.0], time_function: {kind: table, times: [0, 1, 2, 3], "
               "values: [0, 1, -1, 0]}}]}")
    moving = run_scene("turek_hron_cfd1", transient + [sliding]).records
    drag_fixed = np.array([r.quantities["drag"] for r in fixed])
    drag_moving = np.array([r.quantities["drag"] for r in moving])
    assert np.max(np.abs(drag_moving - drag_fixed)) < 5e-3 * drag_fixed[-1], np.abs(drag_moving - drag_fixed)
    assert min(r.quantities["min_mesh_jacobian"] for r in moving) < 0.99  # the mesh really was distorted


def test_an_inverted_mesh_stops_the_run_with_where_and_when():
    push = ("ale={kind: harmonic, stiffening: none, boundary_conditions: [{kind: displacement, boundaries: [cylinder, "
            "flag_interface], value: [0.0, 0.3], time_function: {kind: linear_ramp, a: 1.0, T: 1.0}}]}")
    with pytest.raises(SimulationError, match=r"inverted: min det\(I \+ grad w\) = -?[0-9.e+-]+ <= .* reference position"):
        run_scene("turek_hron_cfd1", [COARSE_CHANNEL, push, "time.mode=transient", "time.dt=0.25", "time.end=1.0",
                                      "output.quantities=[]"])


@pytest.mark.skipif(MPI.COMM_WORLD.size == 1, reason="compares this rank count with a serial run")
def test_fsi1_does_not_depend_on_the_rank_count(fsi1_coarse, shared_tmp):
    parallel = fsi1_coarse.records[-1].quantities
    serial = run_scene("turek_hron_fsi1", [COARSE_CHANNEL], MPI.COMM_SELF,
                       shared_tmp / f"serial{MPI.COMM_WORLD.rank}").records[-1].quantities
    for name in parallel:
        assert abs(parallel[name] - serial[name]) <= 1e-8 * abs(serial[name]), (name, parallel[name], serial[name])


def test_elastic_mesh_motion_gives_the_same_fsi1_solution(fsi1_coarse):
    """The mesh extension is not physics: a linear-elastic extension instead of the harmonic one moves the
    interior nodes differently but leaves the quantities within the discretisation's mesh dependence
    (bound 0.5% for the forces, 1% for the displacements of A)."""
    elastic = run_scene("turek_hron_fsi1", [COARSE_CHANNEL, "ale.kind=elastic", "ale.poisson_ratio=0.3"])
    harmonic_q, elastic_q = fsi1_coarse.records[-1].quantities, elastic.records[-1].quantities
    for name, bound in (("drag", 5e-3), ("lift", 5e-3), ("ux_A", 1e-2), ("uy_A", 1e-2)):
        assert relative_error(elastic_q[name], harmonic_q[name]) < bound, (name, elastic_q[name], harmonic_q[name])
    assert elastic_q["min_mesh_jacobian"] != harmonic_q["min_mesh_jacobian"]  # the mesh did move differently
