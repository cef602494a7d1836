"""Speed/accuracy of the mitral systole scene: mesh refinement and time step against the peak values at
t = 0.3 s (the seed's Table 3/4 maxima) and the cost per step; a second table holds the measures that do
converge under refinement where the peaks (at the clamped corners) do not: band means of the radial leaflet
strain and stress (output.quantities radial_profile) and the flux through the cut behind the posterior leaflet.

    .venv/bin/python benchmarks/mitral_systole.py [--cases 0:0.005 1:0.005 0:0.0025 ...]
    .venv/bin/mpiexec -n 2 .venv/bin/python benchmarks/mitral_systole.py
"""
import argparse
import statistics
import time
from pathlib import Path

import dolfinx_solver  # noqa: F401
import numpy as np
from mpi4py import MPI

from mitral_fsi.config import load_scene
from mitral_fsi.report import contact_zone_extent
from mitral_fsi.simulation import Simulation, SimulationError

SCENE = Path(__file__).resolve().parents[1] / "configs" / "mitral_systole.yaml"
PEAKS = ("von_mises_max", "sigma_x_max", "eps_x_max", "speed_max", "vorticity_max", "lambda_y_max")
SEED = {"von_mises_max": 521e3, "sigma_x_max": 583e3, "eps_x_max": 0.194, "speed_max": 2.39,
        "vorticity_max": 1.07e3, "lambda_y_max": 1.40e3}  # Tables 3-4 at t = 0.3 s (lambda_6 max)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--cases", nargs="+", default=["0:0.01", "0:0.005", "0:0.0025", "1:0.005", "2:0.005"],
                        help="refinement:dt pairs")
    parser.add_argument("--output", default="results/benchmarks/mitral")
    args = parser.parse_args()
    comm = MPI.COMM_WORLD
    rows, converging = [], []
    for case in args.cases:
        level, dt = case.split(":")
        scene = load_scene(SCENE, (f"mesh.refinement={level}", f"time.dt={dt}"))
        start = time.perf_counter()
        simulation = Simulation(scene, comm, f"{args.output}/r{level}_dt{dt}", quiet=True)
        try:
            records = simulation.run()
            status = "t = 0.3 s"
        except SimulationError as err:
            records, status = simulation.records, f"stopped: {str(err)[:60]}"
        wall = time.perf_counter() - start
        q = records[-1].quantities if records else {}
        peaks = " | ".join(f"{q.get(k, float('nan')):.4g}" for k in PEAKS)
        rows.append(f"| {level} | {dt} | {simulation.total_dofs()} | {len(records)} | "
                    f"{statistics.mean(r.newton_iterations for r in records):.2f} | "
                    f"{statistics.mean(r.wall_time for r in records):.2f} | {wall:.0f} | {peaks} | {status} |")
        converging.append(f"| {level} | {dt} | " + " | ".join(_converging(q) + _contact_zone(simulation, q)) + " |")
        if comm.rank == 0:
            print(rows[-1], flush=True)
    if comm.rank == 0:
        print(f"\nranks {comm.size}\n| refinement | dt s | dofs | steps | Newton/step | solve s/step | total s | "
              + " | ".join(PEAKS) + " | end |\n|" + "---|" * (8 + len(PEAKS)))
        print("\n".join(rows))
        print("| seed (COMSOL) | BDF 1-4 | 9876 | | | | | " + " | ".join(f"{SEED[k]:.4g}" for k in PEAKS) + " | |")
        print("\nat t = 0.3 s; radial strain bands 0 (annulus) / 8 (coaptation zone) / mean of 10, radial stress "
              "mean (kPa); pocket: backward / forward flux\n| refinement | dt s | anterior strain | posterior strain | "
              "anterior stress | posterior stress | pocket backward/forward | contact zone from-to mm | "
              "widest gap beneath um | contact width mm | contact p mean / facet peak / nodal max kPa |\n|"
              + "---|" * 11)
        print("\n".join(converging))


def _converging(q: dict) -> list[str]:
    if not q:
        return ["", "", "", "", ""]
    cells = []
    for what in ("strain", "stress"):
        for leaflet in ("anterior", "posterior"):
            bands = [q[f"{leaflet}_radial_{what}_{k}"] for k in range(10)]
            cells.append(f"{bands[0]:.4f} / {bands[8]:.4f} / {statistics.mean(bands):.4f}" if what == "strain"
                         else f"{statistics.mean(bands) / 1e3:.1f}")
    forward, backward = q["posterior_pocket_flux_forward"], q["posterior_pocket_flux_backward"]
    cells.append(f"{backward / forward:.3f}" if forward > 0 else "")
    return cells


def _contact_zone(simulation, q: dict) -> list[str]:
    """The posterior slave face at the last step: where the nodes in contact are (mm above the tip) and the
    widest gap between them and the tip (the seed's 75 um), plus the table's width and pressures."""
    if simulation.contact is None or not q:
        return ["", "", "", ""]
    profile = simulation.contact.pairs[0].face_profile()  # collective; columns s, x, y, p, g, far
    gap = np.where(profile[:, 5] > 0, np.nan, profile[:, 4])
    start, end, widest = contact_zone_extent(profile[:, 0], profile[:, 3], gap)
    pressures = " / ".join(f"{q[f'contact_pressure_{k}'] / 1e3:.1f}" for k in ("mean", "peak", "max"))
    zone = "none" if np.isnan(start) else f"{start * 1e3:.2f}-{end * 1e3:.2f}"
    return [zone, f"{widest * 1e6:.0f}", f"{q['contact_width'] * 1e3:.2f}", pressures]


if __name__ == "__main__":
    main()
