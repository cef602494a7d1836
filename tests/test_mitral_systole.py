"""The mitral systole scene (the seed's model, without leaflet contact yet) on its default mesh, run to
t = 0.3 s, against the bands the seed and the literature it cites give (the geometry is new, so the
numbers are compared with published ranges, not the seed's exact values):

- peak von Mises stress 0.25-0.6 MPa (the range of published mitral models the seed cites; seed 0.52 MPa);
- peak Green strain 0.1-0.25 (seed 0.194; 14% measured ex vivo at 120 mmHg, 22% in vivo at 150 mmHg);
- peak velocity magnitude in the ventricle 1.5-3.5 m/s (seed 2.39 m/s);
- strain higher towards the free edge than towards the annulus (seed; Chen et al. 2004): not yet (xfail).
"""
import numpy as np
import pytest
from mpi4py import MPI
from dolfinx import mesh as dmesh

from conftest import run_scene


@pytest.fixture(scope="module")
def systole():
    return run_scene("mitral_systole")


def test_the_run_reaches_the_end_of_systole(systole):
    assert systole.records[-1].time == pytest.approx(0.3, rel=1e-12)
    assert all(r.dt == pytest.approx(0.005) for r in systole.records)  # no step needed a retry


def test_peak_leaflet_stress_strain_and_flow_speed_are_in_the_published_ranges(systole):
    q = systole.records[-1].quantities
    assert 0.25e6 <= q["von_mises_max"] <= 0.6e6, q["von_mises_max"]
    peak_strain = max(q["eps_x_max"], q["eps_y_max"])
    assert 0.1 <= peak_strain <= 0.25, peak_strain
    assert 1.5 <= q["speed_max"] <= 3.5, q["speed_max"]


def test_leaflet_load_grows_with_the_ventricular_pressure(systole):
    by_time = {round(r.time, 6): r.quantities for r in systole.records}
    stresses = [by_time[t]["von_mises_max"] for t in (0.1, 0.2, 0.3)]
    tractions = [by_time[t]["lambda_y_max"] for t in (0.1, 0.2, 0.3)]
    assert stresses[0] < stresses[1] < stresses[2] and tractions[0] < tractions[1] < tractions[2]


@pytest.mark.xfail(strict=True, reason=(
    "not reproduced yet: without leaflet contact the strain peaks at the clamped annulus (mean largest principal "
    "strain 0.048 within 5 mm of the annulus against 0.043 near the tips; max 0.171 in the fifth of the leaflet "
    "next to the annulus, 0.081 in the fifth at the tip). Expected to change once contact supports the "
    "coaptation zone: this test then passes and strict xfail makes it fail, so it is looked at again."))
def test_strain_is_higher_towards_the_free_edge_than_towards_the_annulus(systole):
    """Mean largest principal Green strain over the leaflet cells within 5 mm of the tip against those
    within 5 mm of the annulus, both leaflets."""
    solid = systole.by_name["solid"]
    derived = next(d for d in systole.derived if any(f.name == "eps_x" for f in d.functions))
    fields = {f.name: f.x.array for f in derived.functions}
    ex, ey, exy = fields["eps_x"], fields["eps_y"], fields["eps_xy"]
    principal = 0.5 * (ex + ey) + np.sqrt((0.5 * (ex - ey)) ** 2 + exy ** 2)
    domain = solid.domain
    msh = domain.mesh
    n_owned = msh.topology.index_map(2).size_local
    midpoints = dmesh.compute_midpoints(msh, 2, np.arange(n_owned, dtype=np.int32))[:, :2]
    comm = MPI.COMM_WORLD

    def edge_points(names):
        facets = domain.facets(names)
        local = dmesh.compute_midpoints(msh, 1, facets)[:, :2] if len(facets) else np.zeros((0, 2))
        return np.concatenate(comm.allgather(local))

    def mean_strain_near(points):
        distance = np.min(np.linalg.norm(midpoints[:, None, :] - points[None, :, :], axis=2), axis=1)
        near = distance < 5e-3
        total = comm.allreduce(float(principal[:n_owned][near].sum()), op=MPI.SUM)
        return total / comm.allreduce(int(near.sum()), op=MPI.SUM)

    near_tip = mean_strain_near(edge_points(("tip_anterior", "tip_posterior")))
    near_annulus = mean_strain_near(edge_points(("annulus_anterior", "annulus_posterior")))
    assert near_tip > near_annulus > 0, (near_tip, near_annulus)
