"""A transient fluid with a manufactured solution (configs/fluid_mms_transient.yaml): every error is in time.

u = (g(t) phi(y), 0), phi = y (1 - y), p = 0, g = t**6 on [0, 1] x [0, 0.5], rho = 1, mu = 0.1, driven by the
body force f_x = phi g' + 2 mu g / rho, with the exact velocity on the sides, no slip below and the (exact)
do-nothing condition on top. The exact solution lies in the Taylor-Hood P2-P1 space and the body force in P2,
so the space-discrete system reproduces it exactly (checked in the steady case to round-off) and the error of a
transient run is the time integrator's alone. Control value u_x(0.5, 0.25) = 0.1875 g(t).
"""
import math

import pytest
from mpi4py import MPI

from conftest import run_scene

SCENE = "fluid_mms_transient"
EXACT_UX_MID = 0.1875  # phi(0.25) g(1)
EXACT_UX_TOP = 0.25    # phi(0.5) g(1)


def _shared_dir(factory, name):
    comm = MPI.COMM_WORLD
    return comm.bcast(str(factory.mktemp(name)) if comm.rank == 0 else None, root=0)


@pytest.fixture(scope="module")
def bdf2_run(tmp_path_factory):
    """The scene as it is: BDF2, dt = 0.05 to t = 1 s."""
    return run_scene(SCENE, output_dir=_shared_dir(tmp_path_factory, "mms_bdf2"))


def test_space_discretisation_is_exact_in_the_steady_case(shared_tmp):
    """Steady, with only the viscous body-force term: -mu phi'' = 2 mu, so u = (phi, 0), p = 0 solve the
    discrete equations exactly (measured errors <= 6e-16)."""
    quantities = run_scene(SCENE, ["time.mode=steady", "fluid.body_force=[{value: [0.2, 0]}]"],
                           output_dir=shared_tmp).records[-1].quantities
    assert quantities["ux_mid"] == pytest.approx(EXACT_UX_MID, abs=1e-13)
    assert quantities["ux_top"] == pytest.approx(EXACT_UX_TOP, abs=1e-13)
    assert abs(quantities["uy_mid"]) < 1e-13
    assert abs(quantities["p_mid"]) < 1e-13


def test_bdf2_ends_on_the_exact_solution_up_to_the_time_error(bdf2_run):
    """20 BDF2 steps: u_x(0.5, 0.25) = 0.188985 at t = 1 (exact 0.1875, +0.79%), u_x(0.3, 0.5) = 0.251710
    (exact 0.25, +0.68%); every step within 2.5e-3 of 0.1875 g(t) (measured at most 1.5e-3, at the end)."""
    records = bdf2_run.records
    assert len(records) == 20
    assert records[-1].time == pytest.approx(1.0, rel=1e-12)
    final = records[-1].quantities
    assert final["ux_mid"] == pytest.approx(EXACT_UX_MID, rel=0.02)
    assert final["ux_top"] == pytest.approx(EXACT_UX_TOP, rel=0.02)
    for record in records:
        assert record.quantities["ux_mid"] == pytest.approx(EXACT_UX_MID * record.time**6, abs=2.5e-3), record.time


def test_pressure_and_transverse_velocity_stay_at_the_time_error(bdf2_run):
    """p = 0 and u_y = 0 exactly; the discrete ones are time errors (they fall 3.8x per halving of dt, like the
    u_x error). At (0.5, 0.25), dt = 0.05, the largest over the run (at t = 1): |p| = 1.14e-4 Pa,
    |u_y| = 2.45e-5 m/s (against u_x ~ 0.19 m/s). Tolerances 2.5x those."""
    p = max(abs(r.quantities["p_mid"]) for r in bdf2_run.records)
    uy = max(abs(r.quantities["uy_mid"]) for r in bdf2_run.records)
    assert p < 3e-4
    assert uy < 6e-5


def test_body_force_on_a_moving_mesh(shared_tmp):
    """ALE: uniform flow (1, 0) through the Turek-Hron channel with the cylinder and flag moving up and down,
    plus a body force (a, 0) ramped in time: the flow stays uniform and the pressure is rho a (x - L) (zero at the
    outlet; the mesh moves in y only, so x = X). Measured: |u - (1, 0)| <= 2.5e-11, |p - exact| <= 3.6e-9 Pa
    of 1250 Pa."""
    import numpy as np

    rho, a, length = 1000.0, 0.5, 2.5
    overrides = [
        "mesh.parameters={size_far: 0.08, size_cylinder: 0.01, size_flag: 0.008}",
        "time.mode=transient", "time.dt=0.05", "time.end=0.4", f"fluid.density={rho}",
        "fluid.boundary_conditions=[{kind: velocity, boundaries: [inlet, walls, cylinder, flag_interface], "
        "value: [1.0, 0.0]}]",
        "ale={kind: harmonic, boundary_conditions: [{kind: displacement, boundaries: [cylinder, flag_interface], "
        "value: [0.0, 0.02], time_function: {kind: table, times: [0, 0.2, 0.4], values: [0, 1, -0.5]}}]}",
        # value * t / 0.4: the full force a at t = end (the loads are refreshed every step)
        f"fluid.body_force=[{{value: [{a}, 0.0], time_function: {{kind: power, T: 0.4, p: 1}}}}]",
        "output.quantities=[]", "output.fields=[]"]
    sim = run_scene("turek_hron_cfd1", overrides, output_dir=shared_tmp)
    fluid = sim.by_name["fluid"]
    comm = MPI.COMM_WORLD
    u = fluid.velocity.x.array.reshape(-1, 2)
    error_u = comm.allreduce(float(np.max(np.abs(u - [1.0, 0.0]), initial=0)), op=MPI.MAX)
    x = fluid.Q.tabulate_dof_coordinates()[:, 0]
    error_p = comm.allreduce(float(np.max(np.abs(fluid.pressure.x.array - rho * a * (x - length)), initial=0)),
                             op=MPI.MAX)
    assert error_u < 1e-9 and error_p < 1e-6, (error_u, error_p)


def _final_error(scheme: str, steps: int, output_dir) -> float:
    simulation = run_scene(SCENE, [f"time.scheme={scheme}", f"time.dt={1.0 / steps}"], MPI.COMM_SELF,
                           output_dir / f"{scheme}_{steps}")
    assert len(simulation.records) == steps
    assert simulation.records[-1].time == pytest.approx(1.0, rel=1e-12)
    return abs(simulation.records[-1].quantities["ux_mid"] - EXACT_UX_MID)


@pytest.mark.serial
@pytest.mark.parametrize("scheme, order", [
    ("bdf1", 1), ("bdf2", 2), ("bdf3", 3), ("bdf4", 4)])
def test_observed_temporal_order_is_the_schemes(scheme, order, tmp_path):
    """Error of u_x(0.5, 0.25) at t = 1 against the exact 0.1875, dt = 1/10, 1/20, 1/40, 1/80 (measured):

        bdf1: 2.128e-2, 1.090e-2, 5.514e-3, 2.772e-3   rates 0.97, 0.98, 0.99
        bdf2: 5.228e-3, 1.485e-3, 3.960e-4, 1.023e-4   rates 1.82, 1.91, 1.95
        bdf3: 1.303e-3, 1.906e-4, 2.568e-5, 3.331e-6   rates 2.77, 2.89, 2.95
        bdf4: 2.690e-4, 1.898e-5, 1.256e-6, 8.071e-8   rates 3.82, 3.92, 3.96

    (the first steps of BDF-k are of the orders the history allows, 1, 2, ...: harmless here, since g = t**6
    makes their local errors O(dt^6))

    g = t**6 has large higher derivatives, so 1/10 -> 1/20 is pre-asymptotic (the scalar model problem
    y' = -lambda (y - g) + g' gives the same rates there: 1.82, 2.73-2.81, 3.77-3.86): the rates over
    1/20 -> 1/40 -> 1/80 must be within 0.2 of the order, the first one within 0.3."""
    errors = [_final_error(scheme, n, tmp_path) for n in (10, 20, 40, 80)]
    rates = [math.log2(errors[i] / errors[i + 1]) for i in range(3)]
    assert abs(rates[0] - order) < 0.3, (errors, rates)
    assert all(abs(r - order) < 0.2 for r in rates[1:]), (errors, rates)


def _adaptive_error(rtol: float, output_dir, comm=MPI.COMM_SELF):
    simulation = run_scene(SCENE, ["time.scheme=adaptive", f"time.rtol={rtol}", "time.dt=0.01", "time.atol=1e-10",
                                   "output.times=[0.5]"], comm, output_dir)
    records = simulation.records
    assert records[-1].time == 1.0 and any(r.time == 0.5 for r in records)  # landed exactly
    return abs(records[-1].quantities["ux_mid"] - EXACT_UX_MID), records


@pytest.mark.serial
def test_adaptive_global_error_falls_with_the_tolerance(tmp_path):
    """The adaptive BDF (orders 1-4) on the manufactured solution: each 10x smaller rtol makes the error at t = 1
    at least 5x smaller on average over three decades, and no decade less than 4x. (Error per step control
    gives a global error ~ rtol^(k/(k+1)), 6.3x per decade at order 4; the whole number of steps makes single
    decades scatter around it.) Measured: 9.20e-5, 1.38e-5, 2.98e-6, 4.47e-7 at rtol 1e-3 .. 1e-6 (35, 50, 66,
    87 steps, order 4 at the end, 2 rejections each): 6.7x, 4.6x, 6.7x, 5.9x on average."""
    results = [_adaptive_error(rtol, tmp_path / f"rtol_{rtol}") for rtol in (1e-3, 1e-4, 1e-5, 1e-6)]
    errors = [e for e, _ in results]
    summary = [(e, len(r), max(x.order for x in r), r[-1].rejected_steps) for e, r in results]
    factors = [errors[i] / errors[i + 1] for i in range(3)]
    assert (errors[0] / errors[-1]) ** (1 / 3) >= 5.0 and min(factors) >= 4.0, (factors, summary)
    assert all(max(x.order for x in r) >= 3 for _, r in results), summary


def test_adaptive_run_is_the_same_on_one_and_two_ranks(shared_tmp):
    """The step sequence and the answer do not depend on the rank count (the error norms are global)."""
    error, records = _adaptive_error(1e-4, shared_tmp / "world", MPI.COMM_WORLD)
    if MPI.COMM_WORLD.size == 1:
        return
    serial_error, serial = _adaptive_error(1e-4, shared_tmp / f"self_{MPI.COMM_WORLD.rank}")
    assert [r.dt for r in records] == pytest.approx([r.dt for r in serial], rel=1e-9)
    assert error == pytest.approx(serial_error, rel=1e-6)


def test_rejected_steps_leave_no_trace_in_the_outputs(shared_tmp):
    """A run with rejected steps (a first step far too large for rtol): the CSV has one row per accepted step,
    times strictly increasing and ending exactly on the output time and the end, and the XDMF holds the fields
    at the output times only."""
    import csv
    import re

    out = shared_tmp / "rejections"
    simulation = run_scene(SCENE, ["time.scheme=adaptive", "time.rtol=1e-4", "time.dt=0.2", "output.times=[0.5]",
                                   "output.fields=[velocity]"], MPI.COMM_WORLD, out)
    records = simulation.records
    assert records[-1].rejected_steps >= 1
    MPI.COMM_WORLD.Barrier()
    rows = list(csv.DictReader(open(out / "quantities.csv")))
    times = [float(r["time"]) for r in rows]
    assert len(rows) == len(records)
    assert all(b > a for a, b in zip(times, times[1:]))
    assert 0.5 in times and times[-1] == 1.0
    written = sorted({float(t) for t in re.findall(r'Time Value="([^"]+)"', (out / "fluid.xdmf").read_text())})
    assert written == [0.5, 1.0]


def test_kept_factorizations_give_the_same_answer_with_fewer_of_them(shared_tmp):
    """Jacobian/LU reuse (newton.reuse_jacobian) against a fresh factorization every Newton iteration: the same
    velocity at t = 1 to 1e-9 relative (both stop at the same residual tolerance), far fewer factorizations."""
    runs = {mode: run_scene(SCENE, ["time.scheme=bdf2", "time.dt=0.05", f"newton.reuse_jacobian={mode}"],
                            MPI.COMM_WORLD, shared_tmp / mode).records for mode in ("never", "transient")}
    fresh, kept = runs["never"], runs["transient"]
    assert kept[-1].quantities["ux_mid"] == pytest.approx(fresh[-1].quantities["ux_mid"], rel=1e-9)
    assert kept[-1].factorizations <= 0.5 * fresh[-1].factorizations, (kept[-1].factorizations,
                                                                      fresh[-1].factorizations)
