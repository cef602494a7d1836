"""A reduced extreme matrix (benchmarks/extremes.py has the whole one and its table in the README): the mitral
scene at the corners of the parameter space, on the coarse time step and mesh, each through the real command.
Every cell must finish or stop with a classified reason: never a traceback, a NaN in the CSV, an unreadable
HDF5 file, a hang or an unexplained exit code."""
import importlib.util
import sys

import pytest

from conftest import ROOT

pytestmark = [pytest.mark.serial, pytest.mark.slow]

spec = importlib.util.spec_from_file_location("extremes", ROOT / "benchmarks" / "extremes.py")
extremes = importlib.util.module_from_spec(spec)
sys.modules["extremes"] = extremes  # dataclasses look their module up while the class is made
spec.loader.exec_module(extremes)

CELLS = [
    extremes.cell("0.5 MPa", "64 kPa", "dt 0.02"),   # softest leaflets under the highest pressure
    extremes.cell("50 MPa", "4 kPa", "dt 0.02"),     # stiffest under the lowest
    extremes.cell(step="dt 0.02", extra=(f"fluid.viscosity={0.1 * extremes.VISCOSITY:g}",), label="viscosity x 0.1"),
    extremes.cell(step="dt 0.02", extra=("contact.penalty=1000",), label="contact penalty 1000"),
]


@pytest.mark.parametrize("cell", CELLS, ids=lambda c: c.name)
def test_an_extreme_cell_ends_finished_or_with_a_classified_reason(cell, tmp_path):
    result = extremes.run_cell(cell, tmp_path, max_wall=600.0)
    assert result["ending"] not in extremes.DEFECTS, result
    assert result["ending"] == "finished" or result["ending"].startswith(("stopped (", "interrupted (")), result
    if result["ending"].startswith("stopped ("):
        assert result["message"], result  # the reason's details: when, where, the SNES reason
