"""Speed/accuracy table of the steady Turek-Hron scenes: CFD1 (drag, lift) and CSM1 (tip displacement)
at three mesh levels: dofs, wall time (setup incl. meshing, and solve), Newton iterations, relative errors
against the published values.

    .venv/bin/python benchmarks/turek_hron_steady.py [--levels 0 1 2]
    .venv/bin/mpiexec -n 2 .venv/bin/python benchmarks/turek_hron_steady.py
"""
import argparse
import time
from pathlib import Path

import dolfinx_solver  # noqa: F401
from mpi4py import MPI

from mitral_fsi.config import load_scene
from mitral_fsi.simulation import Simulation

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
REFERENCES = {"turek_hron_cfd1": {"drag": 14.29, "lift": 1.119},
              "turek_hron_csm1": {"ux_A": -7.187e-3, "uy_A": -6.610e-2}}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--levels", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--output", default="results/benchmarks")
    args = parser.parse_args()
    comm = MPI.COMM_WORLD
    rows = []
    for name, reference in REFERENCES.items():
        for level in args.levels:
            scene = load_scene(CONFIGS / f"{name}.yaml", (f"mesh.refinement={level}",))
            start = time.perf_counter()
            simulation = Simulation(scene, comm, f"{args.output}/{name}_{level}", quiet=True)
            records = simulation.run()
            wall = time.perf_counter() - start
            q = records[-1].quantities
            errors = "  ".join(f"{k} {q[k]:+.5e} ({(q[k] - v) / abs(v):+.2e})" for k, v in reference.items())
            rows.append(f"| {name} | {level} | {simulation.total_dofs()} | {simulation.setup_time:.1f} | "
                        f"{records[-1].wall_time:.1f} | {wall:.1f} | {records[-1].newton_iterations} | {errors} |")
            if comm.rank == 0:
                print(rows[-1], flush=True)
    if comm.rank == 0:
        print(f"\nranks {comm.size}\n| scene | level | dofs | setup s | solve s | total s | Newton its | "
              f"value (relative error) |\n|---|---|---|---|---|---|---|---|")
        print("\n".join(rows))


if __name__ == "__main__":
    main()
