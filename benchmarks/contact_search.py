"""Per-query time of the rock contact search on a coarse (~1k panels) and a fine (~100k
panels) hull mesh at the same block density (the automatic block size of 3 mean panel edges
keeps ~25-30 panels per occupied block), and their ratio. The criterion: ratio < 3,
i.e. the search must not scan all panels (brute force grows ~100x between the two meshes).

Queries are representative of a grounding: the rock tip under the bottom of the fore body,
from 3 m below the keel (clearance, upward ray) to 2 m inside the hull (penetration), with
small heel and trim and any heading. Each query = ``ContactGrid.query`` (one or two ray
marches), exactly what ``SeabedModel.evaluate`` calls per step.

Then the whole-surface search (``rock_contact_search = "surface"``: the tip's ray plus the
rock's fixed surface samples against the hull's underside height field) on three hull
resolutions: its per-query time must stay flat in the panel count too (same criterion).

Usage: ``python benchmarks/contact_search.py [--queries N] [--repeats R]``.
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np
from groundsim.fmus.common.frames import rotation_body_to_earth
from groundsim.fmus.common.hull_mesh import generate_hull
from groundsim.fmus.common.rock_geometry import ConeShape
from groundsim.fmus.seabed.contact_search import (
    SAMPLE_DEPTH_MARGIN,
    SURFACE_SPACING,
    ContactGrid,
    FlankSearch,
    Underside,
    brute_force_contact,
    combine_flank,
)


def make_poses(n: int, seed: int = 7) -> list[tuple[tuple[float, ...], np.ndarray]]:
    """(rock tip in the body frame, rotation body -> earth) of ``n`` grounding poses."""
    rng = np.random.default_rng(seed)
    poses = []
    for _ in range(n):
        roll, pitch = rng.uniform(-0.05, 0.05, 2)
        rot = rotation_body_to_earth(roll, pitch, rng.uniform(-math.pi, math.pi))
        tip = (rng.uniform(0.0, 80.0), rng.uniform(-12.0, 12.0), 11.0 + rng.uniform(-2.0, 3.0))
        poses.append((tip, rot))
    return poses


def make_queries(n: int, seed: int = 7) -> list[tuple[tuple[float, ...], tuple[float, ...]]]:
    """(tip, Earth vertical) in the body frame of the poses of ``make_poses``."""
    # the earth z in the body frame is R^T e_z, the third row of R
    return [(tip, tuple(float(c) for c in rot[2, :])) for tip, rot in make_poses(n, seed)]


def time_queries(grid: ContactGrid, queries, repeats: int) -> float:
    """Best-of-``repeats`` mean time per query [s]."""
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        for tip, down in queries:
            grid.query(tip, down)
        best = min(best, (time.perf_counter() - start) / len(queries))
    return best


def run(n_queries: int = 2000, repeats: int = 3) -> dict[str, float]:
    queries = make_queries(n_queries)
    result: dict[str, float] = {}
    for label, resolution in (("coarse", 6.0), ("fine", 0.6)):
        mesh = generate_hull(resolution=resolution)
        start = time.perf_counter()
        grid = ContactGrid(mesh)
        result[f"{label}_build_s"] = time.perf_counter() - start
        result[f"{label}_panels"] = mesh.n_triangles
        result[f"{label}_block_size_m"] = grid.block_size
        result[f"{label}_panels_per_block"] = grid.mean_panels_per_block
        result[f"{label}_query_us"] = 1e6 * time_queries(grid, queries, repeats)
        if label == "fine":  # the scan the sub-blocks avoid, on a few queries
            start = time.perf_counter()
            for tip, down in queries[:50]:
                brute_force_contact(mesh, tip, down)
            result["fine_brute_force_query_us"] = 1e6 * (time.perf_counter() - start) / 50
    result["ratio_fine_to_coarse"] = result["fine_query_us"] / result["coarse_query_us"]
    return result


def run_surface(
    n_queries: int = 500, repeats: int = 3, spacing: float = SURFACE_SPACING
) -> list[dict[str, float]]:
    """Per-query time of the whole-surface search (the tip's ray plus the rock's surface
    samples against the hull's underside, as ``SeabedModel`` with rock_contact_search =
    'surface') on three hull resolutions, with the reference rock (R = 1 m, 45 degrees)
    sampled down to ``SAMPLE_DEPTH_MARGIN`` of the hull's depth below the keel."""
    poses = make_poses(n_queries)
    rows = []
    for resolution in (6.0, 2.0, 0.6):
        mesh = generate_hull(resolution=resolution)
        grid = ContactGrid(mesh)
        start = time.perf_counter()
        underside = Underside(mesh, spacing)
        build = time.perf_counter() - start
        reach = underside.keel + SAMPLE_DEPTH_MARGIN * underside.depth - 9.5
        flank = FlankSearch(underside, ConeShape(1.0, math.pi / 4.0).samples(spacing, reach))
        queries = [(tip, tuple(float(c) for c in rot[2, :]), rot) for tip, rot in poses]
        best = math.inf
        for _ in range(repeats):
            t0 = time.perf_counter()
            for tip, down, rot in queries:
                combine_flank(grid.query(tip, down), flank.deepest(tip, rot))
            best = min(best, (time.perf_counter() - t0) / len(queries))
        rows.append(
            {
                "panels": mesh.n_triangles,
                "samples": len(flank.samples),
                "underside_build_s": build,
                "tip_query_us": 1e6 * time_queries(grid, [q[:2] for q in queries], repeats),
                "surface_query_us": 1e6 * best,
            }
        )
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--queries", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    result = run(args.queries, args.repeats)
    print(json.dumps({k: round(v, 3) for k, v in result.items()}, indent=2))
    ok = result["ratio_fine_to_coarse"] < 3.0
    print(f"ratio {result['ratio_fine_to_coarse']:.2f} {'< 3: OK' if ok else '>= 3: FAIL'}")
    print("whole-surface search (tip ray + rock surface samples), per query:")
    rows = run_surface(max(args.queries // 4, 50), args.repeats)
    for row in rows:
        print(
            f"  {row['panels']:7d} panels  {row['samples']:5d} samples  "
            f"tip {row['tip_query_us']:7.1f} us  surface {row['surface_query_us']:7.1f} us  "
            f"(underside built in {row['underside_build_s']:.2f} s)"
        )
    ratio = rows[-1]["surface_query_us"] / rows[0]["surface_query_us"]
    flat = ratio < 3.0
    print(f"surface ratio finest/coarsest {ratio:.2f} {'< 3: OK' if flat else '>= 3: FAIL'}")
    return 0 if ok and flat else 1


if __name__ == "__main__":
    raise SystemExit(main())
