"""Speed/accuracy table of the Hertz contact scenes against the analytic line-contact solution
(../shared/reference/benchmarks.md): mesh level, dofs, Newton iterations (summed over the augmented-Lagrangian
passes), AL updates, wall time, errors in the half-width b and the peak pressure p0, the pressure profile error
(max over |x| < 0.8 b, relative to p0), the penetration (-min gap) relative to b; then the same for different
penalty parameters (method penalty and augmented_lagrangian) at one mesh level.

    .venv/bin/python benchmarks/hertz.py [--levels 0 1 2] [--penalty-level 1]
    .venv/bin/mpiexec -n 2 .venv/bin/python benchmarks/hertz.py

Measured (2 cores; P1, AL penalty 1 E/h; b/R = 0.11, where St. Venant-Kirchhoff's geometric nonlinearity and
the finite bodies leave a ~1-2 % floor under the p0 error; see tests/test_contact.py for a small-strain study):

    hertz_cylinder_plane   level  dofs   Newton  AL  total s (1 rank / 2 ranks)  err b %  err p0 %  profile %
                           0      4642   19      6   0.6 / 0.8                   +0.30    -1.62     2.30
                           1      17654  34      8   4.1 / 3.7                   +0.41    -0.90     2.38
                           2      68644  32      9   20.0 / 15.8                 +0.72    -1.47     1.75
    hertz_two_cylinders    0      4652   23      7   0.7                         +1.36    -2.73     3.10
                           1      17774  153     6   16.7 (full load refused:    +1.15    -1.67     3.46
                                                      inverted elements, split)
                           2      69204  38      10  23.4                        +1.41    -2.39     2.89

    penalty (level 0)      kappa  load steps  Newton  AL  err b %  err p0 %  penetration / b
                           1      1           5       -   +5.90    -3.87     4.3e-3
                           10     1           11      -   +1.94    -1.79     4.4e-4
                           100    2           34      -   +2.32    -1.54     4.4e-5
                           1000   4           313     -   +2.27    -1.52     4.4e-6
    augmented Lagrangian   0.1    1           50      16  -0.71    -1.84     4.3e-5
                           1      1           19      6   +0.30    -1.62     3.3e-6
                           10     1           19      4   +1.49    -1.53     2.7e-7
                           100    2           43      3   +2.27    -1.52     7.8e-9
1 and 2 ranks give the same table (iterations and errors to the printed digits).
"""
import argparse
import math
import time
from pathlib import Path

import dolfinx_solver  # noqa: F401
from mpi4py import MPI

import numpy as np

from mitral_fsi.config import load_scene
from mitral_fsi.simulation import Simulation

CONFIGS = Path(__file__).resolve().parents[1] / "configs"


def e_star(scene):
    return 1.0 / sum((1.0 - m.poisson_ratio ** 2) / m.youngs_modulus for m in scene.solid.materials)


def radius(scene):
    p = scene.mesh.parameters
    return p.radius_upper if p.lower_body == "block" else 1.0 / (1.0 / p.radius_upper + 1.0 / p.radius_lower)


def run(name, overrides, comm, output):
    scene = load_scene(CONFIGS / f"{name}.yaml", tuple(overrides))
    start = time.perf_counter()
    sim = Simulation(scene, comm, output, quiet=True)
    records = sim.run()
    wall = time.perf_counter() - start
    q = records[-1].quantities
    P = q["contact_force_y"]
    R, Es = radius(scene), e_star(scene)
    bH = 2.0 * math.sqrt(P * R / (math.pi * Es))
    p0H = 2.0 * P / (math.pi * bH)
    b, p0 = 0.5 * q["contact_width"], q["contact_pressure_max"]
    prof = sim.contact.pairs[0].profile()
    x, p = prof[:, 0], prof[:, 2]
    core = np.abs(x) < 0.8 * bH
    profile = float(np.max(np.abs(p[core] - p0H * np.sqrt(1 - (x[core] / bH) ** 2)))) / p0H
    pair = sim.contact.pairs[0]
    return dict(dofs=sim.total_dofs(), h=pair.h, newton=records[-1].newton_iterations,
                al=int(q["contact_al_iterations"]), setup=sim.setup_time, solve=records[-1].wall_time, wall=wall,
                err_b=(b - bH) / bH, err_p0=(p0 - p0H) / p0H, profile=profile, pen=-q["contact_min_gap"] / bH,
                b_over_R=bH / R, eps=pair.eps)


def row(label, r):
    return (f"| {label} | {r['dofs']} | {r['h']:.4g} | {r['newton']} | {r['al']} | {r['setup']:.1f} | "
            f"{r['solve']:.1f} | {r['wall']:.1f} | {100 * r['err_b']:+.2f} | {100 * r['err_p0']:+.2f} | "
            f"{100 * r['profile']:.2f} | {r['pen']:.1e} |")


HEADER = ("| {} | dofs | h_min | Newton its | AL updates | setup s | solve s | total s | err b % | err p0 % | "
          "profile % | penetration / b |\n|---|---|---|---|---|---|---|---|---|---|---|---|")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--levels", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--penalty-level", type=int, default=0)
    parser.add_argument("--scenes", nargs="+", default=["hertz_cylinder_plane", "hertz_two_cylinders"])
    parser.add_argument("--output", default="results/benchmarks")
    args = parser.parse_args()
    comm = MPI.COMM_WORLD
    say = (lambda s: print(s, flush=True)) if comm.rank == 0 else (lambda s: None)
    say(f"ranks {comm.size}")
    for name in args.scenes:
        say(f"\n{name}: mesh levels (augmented Lagrangian, penalty 1 E/h)\n" + HEADER.format("level"))
        for level in args.levels:
            say(row(str(level), run(name, [f"mesh.refinement={level}"], comm, f"{args.output}/{name}_{level}")))
    name = args.scenes[0]
    say(f"\n{name}, level {args.penalty_level}: penalty parameter (eps = kappa E_min / h)\n"
        + HEADER.format("method, kappa"))
    for method, kappa, steps in (("penalty", 1, 1), ("penalty", 10, 1), ("penalty", 100, 2), ("penalty", 1000, 4),
                                 ("augmented_lagrangian", 0.1, 1), ("augmented_lagrangian", 1, 1),
                                 ("augmented_lagrangian", 10, 1), ("augmented_lagrangian", 100, 2)):
        overrides = [f"mesh.refinement={args.penalty_level}", f"contact.method={method}",
                     f"contact.penalty={kappa}", f"time.load_steps={steps}"]
        try:
            r = run(name, overrides, comm, f"{args.output}/{name}_{method}_{kappa}")
            say(row(f"{method}, {kappa} ({steps} load steps)", r))
        except Exception as err:  # a penalty that does not converge is a result too
            say(f"| {method}, {kappa} ({steps} load steps) | failed: {str(err)[:120]} |")


if __name__ == "__main__":
    main()
