"""The rectangle builder: gmsh on rank 0 -> dolfinx; area, side lengths, the structured cell count, and no
triangle with all three vertices on the boundary (corner triangles would carry a spurious Taylor-Hood
pressure mode between two Dirichlet sides)."""
import dolfinx_solver  # noqa: F401  (initialises MPI/PETSc before dolfinx)

import numpy as np
import pytest
import ufl
from dolfinx import fem
from mpi4py import MPI

from mitral_fsi.meshes import rectangle
from mitral_fsi.meshes.rectangle import CELL_TAGS, FACET_TAGS, Parameters
from conftest import assert_build_is_deterministic, build_mesh_data

comm = MPI.COMM_WORLD
PARAMS = Parameters()
# size 0.3 does not divide either side: the divisions are the even numbers above length / size, height / size
ODD_PARAMS = Parameters(length=1.3, height=0.7, size=0.3)


@pytest.fixture(scope="module", params=[(PARAMS, 0), (PARAMS, 1), (ODD_PARAMS, 0)], ids=["default", "refined", "odd"])
def case(request):
    params, refinement = request.param
    return params, refinement, build_mesh_data(rectangle.build, params, refinement)


def assemble(integrand) -> float:
    return comm.allreduce(fem.assemble_scalar(fem.form(integrand)), op=MPI.SUM)


def test_physical_group_names_and_tags(case):
    _, _, data = case
    expected = {name: (2, tag) for name, tag in CELL_TAGS.items()} | {name: (1, tag) for name, tag in FACET_TAGS.items()}
    assert {name: (group.dim, group.tag) for name, group in data.physical_groups.items()} == expected


def test_area_and_side_lengths(case):
    params, _, data = case
    msh = data.mesh
    one = fem.Constant(msh, 1.0)
    dx = ufl.Measure("dx", domain=msh, subdomain_data=data.cell_tags)
    ds = ufl.Measure("ds", domain=msh, subdomain_data=data.facet_tags)
    assert assemble(one * dx(CELL_TAGS["fluid"])) == pytest.approx(params.length * params.height, rel=1e-12)
    for name, length in (("bottom", params.length), ("top", params.length), ("left", params.height),
                         ("right", params.height)):
        assert assemble(one * ds(FACET_TAGS[name])) == pytest.approx(length, rel=1e-12), name
    # the side x = length is "right", x = 0 "left", y = 0 "bottom": a linear function tells them apart
    x = ufl.SpatialCoordinate(msh)
    assert assemble(x[0] * ds(FACET_TAGS["right"])) == pytest.approx(params.length * params.height, rel=1e-12)
    assert assemble(x[0] * ds(FACET_TAGS["left"])) == pytest.approx(0.0, abs=1e-14)
    assert assemble(x[1] * ds(FACET_TAGS["bottom"])) == pytest.approx(0.0, abs=1e-14)


def test_cells_are_the_structured_grid_at_the_requested_size(case):
    params, refinement, data = case
    nx, ny = params.divisions(refinement)
    h = params.size / 2**refinement
    assert nx % 2 == 0 and ny % 2 == 0
    assert params.length / nx <= h * (1 + 1e-12) and params.height / ny <= h * (1 + 1e-12)
    assert data.mesh.topology.index_map(2).size_global == 2 * nx * ny


def test_no_triangle_has_all_its_vertices_on_the_boundary(case):
    params, _, data = case
    msh = data.mesh
    x = msh.geometry.x
    on_boundary = (np.isclose(x[:, 0], 0.0) | np.isclose(x[:, 0], params.length)
                   | np.isclose(x[:, 1], 0.0) | np.isclose(x[:, 1], params.height))
    num_cells = msh.topology.index_map(2).size_local
    nodes = msh.geometry.dofmaps[0][:num_cells]
    assert comm.allreduce(int(on_boundary[nodes].all(axis=1).sum()), op=MPI.SUM) == 0


def test_divisions():
    assert PARAMS.divisions(0) == (10, 6) and PARAMS.divisions(1) == (20, 10)
    assert Parameters(length=1.0, height=1.0, size=0.25).divisions(0) == (4, 4)  # exact multiples stay
    assert Parameters(length=0.1, height=0.1, size=1.0).divisions(0) == (2, 2)


def test_build_is_deterministic():
    """Two builds give the same nodes and triangles (gmsh only, on rank 0)."""
    assert_build_is_deterministic(rectangle.build, PARAMS)


@pytest.mark.parametrize("invalid", [{"length": 0.0}, {"height": -0.5}, {"size": 0.0}, {"size": float("inf")}])
def test_invalid_parameters_are_rejected(invalid):
    with pytest.raises(ValueError, match="must be positive"):
        Parameters(**invalid)
