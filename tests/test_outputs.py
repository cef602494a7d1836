"""Outputs: the XDMF time series and the CSV are complete and readable by independent tools (h5py, csv)."""
import csv

import h5py
import numpy as np
import pytest
from mpi4py import MPI

from conftest import run_scene


def test_xdmf_and_csv_hold_the_fields_and_steps(shared_tmp):
    out = shared_tmp / "cfd1"
    simulation = run_scene("turek_hron_cfd1", ["mesh.parameters={size_far: 0.08, size_cylinder: 0.01, size_flag: 0.016}"],
                           output_dir=out)
    MPI.COMM_WORLD.Barrier()
    if MPI.COMM_WORLD.rank != 0:
        return
    with h5py.File(out / "fluid.h5", "r") as h5:
        assert set(h5["Function"].keys()) == {"velocity", "pressure"}
        nodes = h5["Mesh/mesh/geometry"].shape[0]
        velocity = h5["Function/velocity"]
        assert list(velocity.keys()) == ["0"]  # the steady solution, written at t = 0
        u = velocity["0"][:]
        assert u.shape[0] == nodes
        # inflow maximum 1.5 U = 0.3 m/s; the flow accelerates beside the cylinder but stays bounded
        assert 0.3 <= np.max(np.linalg.norm(u, axis=1)) < 0.6
    assert (out / "fluid.xdmf").read_text().count("<Attribute") == 2
    with open(out / "quantities.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 1
    assert np.isclose(float(rows[0]["drag"]), simulation.records[0].quantities["drag"], rtol=1e-14)
    assert int(rows[0]["newton_iterations"]) >= 1


def test_derived_fields_are_cell_data_and_their_extremes_are_in_the_csv(shared_tmp):
    out = shared_tmp / "csm1"
    simulation = run_scene("turek_hron_csm1", ["output.fields=[displacement, von_mises, sigma_x, eps_x]"],
                           output_dir=out)
    q = simulation.records[-1].quantities
    MPI.COMM_WORLD.Barrier()
    if MPI.COMM_WORLD.rank != 0:
        return
    with h5py.File(out / "solid.h5", "r") as h5:
        cells = h5["Mesh/mesh/topology"].shape[0]
        von_mises = h5["Function/von_mises/0"][:].ravel()
        sigma_x = h5["Function/sigma_x/0"][:].ravel()
    assert von_mises.shape == (cells,) and sigma_x.shape == (cells,)
    assert np.isclose(von_mises.max(), q["von_mises_max"], rtol=1e-14)
    assert np.isclose(sigma_x.min(), q["sigma_x_min"], rtol=1e-14)
    assert q["sigma_x_min"] < 0 < q["sigma_x_max"]  # a bent bar: tension on top, compression below
    assert np.all(von_mises >= 0)


@pytest.mark.serial
def test_mesh_command_writes_the_tagged_mesh(tmp_path):
    import subprocess
    import sys
    from pathlib import Path
    from conftest import CONFIGS
    from mitral_fsi.meshes import mitral_2d
    command = Path(sys.executable).with_name("mitral-fsi")
    done = subprocess.run([str(command), "mesh", str(CONFIGS / "mitral_systole.yaml"), "--output", str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    with h5py.File(tmp_path / "mesh.h5", "r") as h5:
        cell_values = set(np.unique(h5["MeshTags/cell_tags/Values"][:]).tolist())
        facet_values = set(np.unique(h5["MeshTags/facet_tags/Values"][:]).tolist())
    assert cell_values == set(mitral_2d.CELL_TAGS.values())
    assert facet_values == set(mitral_2d.FACET_TAGS.values())
    assert (tmp_path / "mesh.png").stat().st_size > 10_000
