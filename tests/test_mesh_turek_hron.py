"""The Turek-Hron builder: gmsh on rank 0 -> dolfinx, checked by assembling areas and lengths over the tags.

Straight boundaries are meshed exactly, so their lengths must match to rounding. Arcs are meshed by chords
whose end points lie on the exact circle: an arc of length s cut into chords no longer than h is longer than
its polygon by at most s h^2 / (24 r^2) and encloses at most s h^2 / (12 r) more area than it (between arc and
chords). The tests use these bounds one-sided, with h = 1.5 x the nominal element size on the arc (gmsh's
chords may exceed the target a little), so they also check that the arcs are meshed at the requested size.
"""
import dolfinx_solver  # noqa: F401  (initialises MPI/PETSc before dolfinx)

import math

import numpy as np
import pytest
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI

from mitral_fsi.meshes import turek_hron
from mitral_fsi.meshes.turek_hron import CELL_TAGS, FACET_TAGS, Parameters
from conftest import assert_build_is_deterministic, build_mesh_data

comm = MPI.COMM_WORLD
PARAMS = Parameters()
# Chords on the arcs may exceed the nominal element size by this factor.
CHORD_SIZE_FACTOR = 1.5


def mesh_from_builder(params: Parameters, refinement: int):
    return build_mesh_data(turek_hron.build, params, refinement)


@pytest.fixture(scope="module")
def mesh_data():
    return mesh_from_builder(PARAMS, 0)


def assemble(integrand) -> float:
    return comm.allreduce(fem.assemble_scalar(fem.form(integrand)), op=MPI.SUM)


def measures(mesh_data):
    msh = mesh_data.mesh
    dx = ufl.Measure("dx", domain=msh, subdomain_data=mesh_data.cell_tags)
    ds = ufl.Measure("ds", domain=msh, subdomain_data=mesh_data.facet_tags)
    dS = ufl.Measure("dS", domain=msh, subdomain_data=mesh_data.facet_tags)
    return fem.Constant(msh, 1.0), dx, ds, dS


# Exact geometry of the benchmark: the bar of half-height a is trimmed by the disk where the circle meets
# y = cy +- a, i.e. at x0 = cx + sqrt(r^2 - a^2); the clamp is the arc of half-angle asin(a / r) between.
R = PARAMS.cylinder_radius
HALF_HEIGHT = PARAMS.flag_height / 2
CLAMP_HALF_ANGLE = math.asin(HALF_HEIGHT / R)
FLAG_START_X = PARAMS.cylinder_center_x + math.sqrt(R**2 - HALF_HEIGHT**2)
CLAMP_LENGTH = 2 * R * CLAMP_HALF_ANGLE
CYLINDER_LENGTH = 2 * math.pi * R - CLAMP_LENGTH
# The part of the bar rectangle [cx, x_end] x [cy - a, cy + a] inside the disk: int_{-a}^{a} sqrt(r^2 - y^2) dy.
BAR_INSIDE_DISK_AREA = HALF_HEIGHT * math.sqrt(R**2 - HALF_HEIGHT**2) + R**2 * CLAMP_HALF_ANGLE
FLAG_AREA = (PARAMS.flag_end_x - PARAMS.cylinder_center_x) * PARAMS.flag_height - BAR_INSIDE_DISK_AREA
FLUID_AREA = PARAMS.length * PARAMS.height - math.pi * R**2 - FLAG_AREA
FLAG_INTERFACE_LENGTH = 2 * (PARAMS.flag_end_x - FLAG_START_X) + PARAMS.flag_height

# The largest chord on each arc: the cylinder arc is meshed at size_cylinder; the clamp lies on both the
# cylinder and the flag, so it gets the smaller of the two sizes.
CYLINDER_CHORD = CHORD_SIZE_FACTOR * PARAMS.size_cylinder
CLAMP_CHORD = CHORD_SIZE_FACTOR * min(PARAMS.size_cylinder, PARAMS.size_flag)


def arc_length_deficit(arc_length, chord):
    return arc_length * chord**2 / (24 * R**2)


def arc_area_excess(arc_length, chord):
    return arc_length * chord**2 / (12 * R)


def test_physical_group_names_and_tags(mesh_data):
    expected = {name: (2, tag) for name, tag in CELL_TAGS.items()}
    expected |= {name: (1, tag) for name, tag in FACET_TAGS.items()}
    assert {name: (group.dim, group.tag) for name, group in mesh_data.physical_groups.items()} == expected


def test_areas(mesh_data):
    one, dx, _, _ = measures(mesh_data)
    fluid_area = assemble(one * dx(CELL_TAGS["fluid"]))
    flag_area = assemble(one * dx(CELL_TAGS["flag"]))
    # The chords of the wetted cylinder arc cut into the disk, so the fluid polygon is a little larger than the
    # exact fluid; the same holds for the flag at the clamp.
    assert FLUID_AREA - 1e-12 <= fluid_area <= FLUID_AREA + arc_area_excess(CYLINDER_LENGTH, CYLINDER_CHORD)
    assert FLAG_AREA - 1e-12 <= flag_area <= FLAG_AREA + arc_area_excess(CLAMP_LENGTH, CLAMP_CHORD)


def test_straight_boundary_lengths(mesh_data):
    one, _, ds, dS = measures(mesh_data)
    assert assemble(one * ds(FACET_TAGS["inlet"])) == pytest.approx(PARAMS.height, rel=1e-12)
    assert assemble(one * ds(FACET_TAGS["outlet"])) == pytest.approx(PARAMS.height, rel=1e-12)
    assert assemble(one * ds(FACET_TAGS["walls"])) == pytest.approx(2 * PARAMS.length, rel=1e-12)
    # Interior facets: the interface is shared by fluid and flag cells.
    interface_length = assemble(one * dS(FACET_TAGS["flag_interface"]))
    assert interface_length == pytest.approx(FLAG_INTERFACE_LENGTH, rel=1e-12)
    # No interface facet is counted on the boundary as well.
    assert assemble(one * ds(FACET_TAGS["flag_interface"])) == 0.0


def test_arc_lengths(mesh_data):
    one, _, ds, _ = measures(mesh_data)
    cylinder_length = assemble(one * ds(FACET_TAGS["cylinder"]))
    clamp_length = assemble(one * ds(FACET_TAGS["flag_clamp"]))
    assert CYLINDER_LENGTH - arc_length_deficit(CYLINDER_LENGTH, CYLINDER_CHORD) <= cylinder_length
    assert cylinder_length <= CYLINDER_LENGTH + 1e-12
    assert CLAMP_LENGTH - arc_length_deficit(CLAMP_LENGTH, CLAMP_CHORD) <= clamp_length <= CLAMP_LENGTH + 1e-12


def test_interface_facets_are_exactly_the_fluid_flag_facets(mesh_data):
    msh, cell_tags, facet_tags = mesh_data.mesh, mesh_data.cell_tags, mesh_data.facet_tags
    cell_map = msh.topology.index_map(2)
    num_local_cells = cell_map.size_local + cell_map.num_ghosts
    tag_of_cell = np.full(num_local_cells, -1, dtype=np.int32)
    tag_of_cell[cell_tags.indices] = cell_tags.values
    # Every local cell, ghosts included, is fluid or flag: the check below sees both sides of each owned facet.
    assert np.all(np.isin(tag_of_cell, list(CELL_TAGS.values())))

    msh.topology.create_connectivity(1, 2)
    facet_to_cells = msh.topology.connectivity(1, 2)
    num_owned_facets = msh.topology.index_map(1).size_local
    fluid_flag_facets = {
        facet
        for facet in range(num_owned_facets)
        if sorted(tag_of_cell[facet_to_cells.links(facet)]) == [CELL_TAGS["fluid"], CELL_TAGS["flag"]]
    }
    interface_facets = facet_tags.find(FACET_TAGS["flag_interface"])
    owned_interface_facets = set(interface_facets[interface_facets < num_owned_facets].tolist())
    assert owned_interface_facets == fluid_flag_facets
    assert comm.allreduce(len(owned_interface_facets), op=MPI.SUM) > 0


def test_point_a_is_a_vertex(mesh_data):
    distances = np.linalg.norm(mesh_data.mesh.geometry.x[:, :2] - np.array(PARAMS.point_a), axis=1)
    nearest = comm.allreduce(distances.min(initial=np.inf), op=MPI.MIN)
    assert nearest < 1e-14


def test_refinement_quadruples_the_cells(mesh_data):
    cells_at_0 = mesh_data.mesh.topology.index_map(2).size_global
    cells_at_1 = mesh_from_builder(PARAMS, 1).mesh.topology.index_map(2).size_global
    assert 6_000 <= cells_at_0 <= 12_000
    assert 3.5 <= cells_at_1 / cells_at_0 <= 4.5


def test_build_is_deterministic():
    """Two builds give the same nodes and triangles (gmsh only, on rank 0)."""
    assert_build_is_deterministic(turek_hron.build, PARAMS)


@pytest.mark.parametrize(
    "invalid",
    [{"flag_height": 0.1}, {"cylinder_center_y": 0.04}, {"flag_length": 2.3}, {"flag_length": 0.0}, {"size_flag": 0.0}],
)
def test_invalid_parameters_are_rejected(invalid):
    with pytest.raises(ValueError):
        Parameters(**invalid)
