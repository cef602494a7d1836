import dolfinx_solver  # noqa: F401  -- loads the MPICH library before dolfinx/petsc4py, in every test process

from pathlib import Path

import pytest
from mpi4py import MPI

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"


@pytest.fixture
def shared_tmp(tmp_path):
    """One temporary folder for all ranks (pytest's tmp_path differs per rank under mpiexec)."""
    return Path(MPI.COMM_WORLD.bcast(str(tmp_path) if MPI.COMM_WORLD.rank == 0 else None, root=0))


def run_scene(name: str, overrides=(), comm=MPI.COMM_WORLD, output_dir=None):
    """Runs configs/<name>.yaml in-process; returns the simulation (records, fields, output folder)."""
    from mitral_fsi.config import load_scene
    from mitral_fsi.simulation import Simulation

    scene = load_scene(CONFIGS / f"{name}.yaml", tuple(overrides))
    simulation = Simulation(scene, comm, output_dir, quiet=True)
    simulation.run()
    return simulation


def assert_build_is_deterministic(build, params):
    """A gmsh builder gives the same nodes and triangles twice (gmsh only, on rank 0)."""
    import gmsh
    import numpy as np

    if MPI.COMM_WORLD.rank != 0:
        return
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        meshes = []
        for _ in range(2):
            gmsh.clear()
            build(params, 0)
            node_tags, coordinates, _ = gmsh.model.mesh.getNodes()
            _, _, triangle_nodes = gmsh.model.mesh.getElements(2)
            meshes.append((node_tags, coordinates, np.concatenate(triangle_nodes)))
    finally:
        gmsh.finalize()
    for first, second in zip(*meshes, strict=True):
        np.testing.assert_array_equal(first, second)
