"""System tests on the Turek-Hron steady scenes against the published values
(../shared/reference/benchmarks.md): CFD1 (fluid only) and CSM1 (solid only)."""
import numpy as np
import pytest
from mpi4py import MPI

from conftest import run_scene

CFD1_DRAG, CFD1_LIFT = 14.29, 1.119
CSM1_UX, CSM1_UY = -7.187e-3, -6.610e-2
# A coarse size set (element sizes x 2-4 of the default) for refinement studies that fit the CI budget.
COARSE_CHANNEL = "mesh.parameters={size_far: 0.08, size_cylinder: 0.01, size_flag: 0.016}"


def relative_error(value, reference):
    return abs(value - reference) / abs(reference)


@pytest.fixture(scope="module")
def cfd1():
    return run_scene("turek_hron_cfd1")


@pytest.fixture(scope="module")
def csm1():
    return run_scene("turek_hron_csm1")


def test_cfd1_drag_and_lift_match_the_benchmark(cfd1):
    q = cfd1.records[-1].quantities
    assert relative_error(q["drag"], CFD1_DRAG) < 0.01, q
    assert relative_error(q["lift"], CFD1_LIFT) < 0.05, q


def test_cfd1_surface_force_is_the_less_accurate_estimate(cfd1):
    """The sigma.n integral is biased low on moderate meshes (benchmarks.md); the consistent force is not."""
    q = cfd1.records[-1].quantities
    assert q["drag_surface"] < q["drag"]
    assert relative_error(q["drag"], CFD1_DRAG) < relative_error(q["drag_surface"], CFD1_DRAG)
    assert relative_error(q["drag_surface"], CFD1_DRAG) < 0.02  # same physics, discretisation-size bias


def test_cfd1_assembles_only_fluid_fields(cfd1):
    assert [p.name for p in cfd1.physics] == ["fluid"]
    assert [u.name for u in cfd1.solver.unknowns] == ["velocity", "pressure"]
    # the fluid sub-mesh excludes the flag: no dofs live on solid cells
    assert cfd1.physics[0].domain.mesh.topology.index_map(2).size_global < \
        cfd1.parent.mesh.topology.index_map(2).size_global


def test_csm1_tip_displacement_matches_the_benchmark(csm1):
    q = csm1.records[-1].quantities
    assert relative_error(q["uy_A"], CSM1_UY) < 0.01, q
    assert relative_error(q["ux_A"], CSM1_UX) < 0.03, q


def test_csm1_assembles_only_the_displacement(csm1):
    assert [u.name for u in csm1.solver.unknowns] == ["displacement"]
    assert csm1.physics[0].domain.mesh.topology.index_map(2).size_global < \
        csm1.parent.mesh.topology.index_map(2).size_global / 5


@pytest.mark.serial
def test_cfd1_error_decreases_over_three_mesh_levels():
    errors = []
    for level in (0, 1, 2):
        q = run_scene("turek_hron_cfd1", [COARSE_CHANNEL, f"mesh.refinement={level}"]).records[-1].quantities
        errors.append((relative_error(q["drag"], CFD1_DRAG), relative_error(q["lift"], CFD1_LIFT)))
    drag, lift = np.array(errors).T
    assert np.all(np.diff(drag) < 0) and np.all(np.diff(lift) < 0), errors
    assert drag[-1] < 0.002 and lift[-1] < 0.01, errors  # measured 7e-5 and 2.4e-3 at level 2


@pytest.mark.serial
def test_csm1_error_decreases_over_three_mesh_levels():
    errors = []
    for level in (0, 1, 2):
        q = run_scene("turek_hron_csm1", [f"mesh.refinement={level}"]).records[-1].quantities
        errors.append(relative_error(q["uy_A"], CSM1_UY))
    assert np.all(np.diff(errors) < 0), errors
    assert errors[-1] < 1e-4, errors  # measured 4.2e-4, 1.3e-4, 1.8e-5


@pytest.mark.skipif(MPI.COMM_WORLD.size == 1, reason="compares this rank count with a serial run")
@pytest.mark.parametrize("scene, overrides", [("turek_hron_cfd1", [COARSE_CHANNEL]), ("turek_hron_csm1", [])])
def test_quantities_do_not_depend_on_the_rank_count(scene, overrides, shared_tmp):
    """The same scene on all ranks and on each rank alone (COMM_SELF): equal quantities to 1e-8."""
    parallel = run_scene(scene, overrides, MPI.COMM_WORLD, shared_tmp / "parallel").records[-1].quantities
    serial = run_scene(scene, overrides, MPI.COMM_SELF, shared_tmp / f"serial{MPI.COMM_WORLD.rank}").records[-1].quantities
    assert parallel.keys() == serial.keys()
    for name in parallel:
        assert abs(parallel[name] - serial[name]) <= 1e-8 * abs(serial[name]), (name, parallel[name], serial[name])
