"""Cost and accuracy of the tabulated nonlinear restoring (fmus/ship_dynamics/restoring_table.py).

Per evaluation (best of ``--repeats`` loops of ``--calls`` calls at poses spread over the
table): ``RestoringTable.load`` against the exact ``HullHydrostatics.restoring_load`` and
against ShipDynamics' linear restoring lines (``_make_rates``: fz, mphi, mth from C and the
offset from the equilibrium). Build: wall time and exact evaluations on the generated
reference hull (``generate_hull()``, 2 m panels, about 9,500) and at 4 m. Then what the table
would add to the 40-s reference case (2,000 RK4 steps of 0.02 s, four stages each) against
its recorded cost (docs/performance.md) and against the exact restoring.

``--accuracy`` also prints the accuracy table of docs/theory.md §9.10 for both meshes: the
largest error at all cell centres and at 1000 random poses relative to rho g V and rho g V x
the mesh size, the same at the centres of the eight cells about the equilibrium, the
small-motion stiffness error, the error at 10 deg heel with a
2 m bow rise, and the mesh's own error (4 m against 2 m exact) at the same poses.

    python benchmarks/restoring_table.py [--calls 20000] [--repeats 5] [--accuracy]
"""

from __future__ import annotations

import argparse
import itertools
import math
import time

import numpy as np
from groundsim.fmus.common.hull_mesh import generate_hull
from groundsim.fmus.ship_dynamics.hydrostatics import HullHydrostatics
from groundsim.fmus.ship_dynamics.restoring_table import RestoringTable

G = 9.80665
#: G below the waterline, KG 7 m: the loading of tests/ship_dynamics/test_restoring_*.py, whose
#: equilibrium with G on the vertical through B is upright at the design waterline
Z_G = 4.0
#: the 40-s reference case: 0.02-s macro steps, one RK4 sub-step each (max_internal_step
#: 0.05 s), four stages: 8,000 restoring evaluations (docs/reference_cases.md §4)
REFERENCE_EVALUATIONS = 40.0 / 0.02 * 4
#: its recorded wall time through FMI, docs/performance.md §1 [s]
REFERENCE_SECONDS = 0.48


def loaded_hull(resolution: float) -> tuple[HullHydrostatics, float, np.ndarray, float]:
    mesh = generate_hull(resolution=resolution)
    hull = HullHydrostatics(mesh.vertices, mesh.triangles)
    props = hull.properties(z_g=Z_G)
    g_centre = np.array((props.x_b, props.y_b, Z_G))
    return hull, props.displacement, g_centre, float(np.ptp(mesh.vertices, axis=0).max())


def poses(n: int, ranges: tuple[float, float, float], seed: int = 3) -> list[tuple[float, ...]]:
    rng = np.random.default_rng(seed)
    return [tuple(float(v) for v in rng.uniform(-1.0, 1.0, 3) * ranges) for _ in range(n)]


def per_call_us(function, points, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        for d, r, p in points:
            function(d, r, p)
        best = min(best, time.perf_counter() - start)
    return best / len(points) * 1e6


def linear_lines(stiffness: np.ndarray, equilibrium: tuple[float, float, float]):
    """The model's linear restoring lines as a closure, as ``_make_rates`` has them."""
    c33, c35, c44, c55 = (float(stiffness[i, j]) for i, j in ((0, 0), (0, 2), (1, 1), (2, 2)))
    dn0, phi0, theta0 = equilibrium

    def restoring(dn: float, phi: float, theta: float) -> tuple[float, float, float]:
        ed, ephi, eth = dn - dn0, phi - phi0, theta - theta0
        fz = c33 * ed + c35 * eth
        mphi = c44 * ephi
        mth = c35 * ed + c55 * eth
        return fz, mphi, mth

    return restoring


def timing(args: argparse.Namespace) -> None:
    for resolution in (2.0, 4.0):
        hull, mass, g_centre, _ = loaded_hull(resolution)
        builds = []
        for _ in range(3):
            start = time.perf_counter()
            table = RestoringTable.build(hull, mass, g_centre, (0.0, 0.0, 0.0))
            builds.append(time.perf_counter() - start)
        ranges = tuple(float(a[-1] - a[len(a) // 2]) for a in table.axes)
        points = poses(args.calls, ranges)
        exact_points = points[: max(50, args.calls // 100)]
        t_table = per_call_us(table.load, points, args.repeats)
        t_exact = per_call_us(
            lambda d, r, p, hull=hull, g_centre=g_centre, mass=mass: hull.restoring_load(
                (d, r, p), g_centre, mass
            ),
            exact_points,
            max(1, args.repeats // 2),
        )
        stiffness = hull.stiffness((0.0, 0.0, 0.0), g_centre, mass)
        t_linear = per_call_us(linear_lines(stiffness, (0.0, 0.0, 0.0)), points, args.repeats)
        print(f"generate_hull(resolution={resolution}): {len(hull.triangles)} panels")
        print(
            f"  build: {table.evaluations} exact evaluations, best {min(builds):.3f} s, "
            f"median {sorted(builds)[1]:.3f} s ({min(builds) / table.evaluations * 1e3:.2f} ms each)"
        )
        print(f"  RestoringTable.load:              {t_table:8.2f} us/evaluation")
        print(f"  HullHydrostatics.restoring_load:  {t_exact:8.1f} us/evaluation")
        print(f"  linear restoring lines:           {t_linear:8.2f} us/evaluation")
        added = REFERENCE_EVALUATIONS * (t_table - t_linear) * 1e-6
        exact_added = REFERENCE_EVALUATIONS * (t_exact - t_linear) * 1e-6
        print(
            f"  40-s reference case ({REFERENCE_EVALUATIONS:.0f} evaluations, recorded "
            f"{REFERENCE_SECONDS} s): table adds {added:.3f} s "
            f"({(REFERENCE_SECONDS + added) / REFERENCE_SECONDS:.2f}x, plus the build), "
            f"exact adds {exact_added:.2f} s "
            f"({(REFERENCE_SECONDS + exact_added) / REFERENCE_SECONDS:.1f}x)"
        )


def cell_centres(table: RestoringTable) -> list[tuple[float, ...]]:
    mids = [0.5 * (a[1:] + a[:-1]) for a in table.axes]
    return [tuple(float(v) for v in p) for p in itertools.product(*mids)]


def accuracy() -> None:
    fine = loaded_hull(2.0)
    hull_f, mass, g_centre, size = fine
    coarse = loaded_hull(4.0)
    hull_c = coarse[0]
    print("\naccuracy (G at z = 4 m on the vertical through B of each mesh, equilibrium upright)")
    header = (
        "| mesh | cell centres: F_z / (rho g V) | M_phi / (rho g V L) | M_theta / (rho g V L) "
        "| 1000 random poses in the table, same | inner 8 cells, same | small-motion stiffness (rel.) "
        "| 10 deg heel, 2 m bow rise: F_z / (rho g V), M_phi, M_theta (rel.) |"
    )
    print(header)
    print("|" + "---|" * 8)
    for name, (hull, m, gc, length) in (("2 m", fine), ("4 m", coarse)):
        table = RestoringTable.build(hull, m, gc, (0.0, 0.0, 0.0))
        weight = G * m
        scale = weight * np.array((1.0, length, length))
        centres = cell_centres(table)
        errors = np.array(
            [np.abs(np.array(table.load(*p)) - hull.restoring_load(p, gc, m)) for p in centres]
        )
        worst = (errors / scale).max(axis=0)
        half = tuple(float(a[-1] - a[len(a) // 2]) for a in table.axes)
        sampled = np.array(
            [
                np.abs(np.array(table.load(*p)) - hull.restoring_load(p, gc, m)) / scale
                for p in poses(1000, half, seed=11)
            ]
        ).max(axis=0)
        inner_points = [
            tuple(
                float(a[len(a) // 2] + s * 0.5 * (a[len(a) // 2 + 1] - a[len(a) // 2]))
                for a, s in zip(table.axes, signs)
            )
            for signs in itertools.product((-1.0, 1.0), repeat=3)
        ]
        inner = max(
            float(np.max(np.abs(np.array(table.load(*p)) - hull.restoring_load(p, gc, m)) / scale))
            for p in inner_points
        )
        k = hull.stiffness((0.0, 0.0, 0.0), gc, m)
        small = 0.0
        for j, step in enumerate((0.01, 1e-3, 1e-3)):
            eta = np.zeros(3)
            eta[j] = step
            linear = k @ eta
            small = max(
                small,
                float(
                    np.max(
                        np.abs(np.array(table.load(*eta)) - linear) / np.abs(k[:, j] * step).max()
                    )
                ),
            )
        x_f = hull.properties().x_f
        theta = 2.0 / (0.5 * 174.0 - x_f)  # 2 m at the forward perpendicular, pivoting at the LCF
        pose = (x_f * theta, math.radians(10.0), theta)
        exact = np.array(hull.restoring_load(pose, gc, m))
        # F_z is nearly zero there (a pivot about the LCF keeps the volume): relative to the weight
        rel = np.abs(np.array(table.load(*pose)) - exact) / np.array((weight, *np.abs(exact[1:])))
        print(
            f"| {name} | {worst[0]:.1e} | {worst[1]:.1e} | {worst[2]:.1e} | "
            + ", ".join(f"{v:.1e}" for v in sampled)
            + f" | {inner:.1e} | {small:.1e} | "
            + ", ".join(f"{v:.1e}" for v in rel)
            + " |"
        )
    # the mesh's own error at the same poses (same mass and G): 4 m against 2 m exact
    table = RestoringTable.build(hull_f, mass, g_centre, (0.0, 0.0, 0.0))
    scale = G * mass * np.array((1.0, size, size))
    mesh = np.array(
        [
            np.abs(
                np.array(hull_c.restoring_load(p, g_centre, mass))
                - hull_f.restoring_load(p, g_centre, mass)
            )
            for p in cell_centres(table)
        ]
    )
    print(
        "mesh error at the cell centres, 4 m against 2 m exact (same m, G): "
        + ", ".join(f"{v:.1e}" for v in (mesh / scale).max(axis=0))
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--accuracy", action="store_true")
    args = parser.parse_args()
    timing(args)
    if args.accuracy:
        accuracy()


if __name__ == "__main__":
    main()
