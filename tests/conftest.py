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
