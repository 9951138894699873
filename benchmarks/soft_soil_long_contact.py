"""The soft soil's evaluate on long contacts (a ship at rest on a gentle slope), against the
contact search before the corner-radius cut, in one process.

    python benchmarks/soft_soil_long_contact.py [--rounds 7]

Poses: the end of a Table-1-type run (``examples/soft_grounding_test1.toml`` with its impact
speed V and upper slope 1/X, FMI-free in the co-simulation's scheme, ``direct_coupling =
"macro_step"``): test 1 (2.5 m/s) at 1:12, the example, and test 2 (5.1 m/s) at 1:11, 1:13 and
1:15, where the bow comes to rest with thousands of panels of the 600k-panel hull buried.
At each pose ``SoftSeabed.evaluate`` is timed (contact geometry recomputed at every call; CPU
time of this process) now and with the baseline contact search (``contact_at_baseline``: every
candidate panel of the culled blocks gathered whole and its corners transformed, the code
before), in interleaved rounds; both must return the same force, moment, penetration and
contact point bit for bit (the script stops otherwise). Figures: docs/performance.md §11.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

import groundsim.fmus.seabed.soft_soil as soft_soil
import numpy as np
from groundsim.fmus.seabed.soft_soil import _ZERO_INDEX, BOTTOM_CONE_COS, buried_part
from groundsim.orchestrator.coupling.master import exit_process
from groundsim.orchestrator.run import run_scenario
from groundsim.orchestrator.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "soft_grounding_test1.toml"
CASES = ((2.5, 12.0), (5.1, 11.0), (5.1, 13.0), (5.1, 15.0))


def contact_at_baseline(self, r, position, super_bound):
    """``SoftSeabed._contact_at`` as it was (every candidate gathered whole): the baseline."""
    bed = self.bed
    # two-level cull: super-blocks, then the blocks inside the ones near the bed
    near_super = np.flatnonzero(super_bound < 0.0)
    if near_super.size == 0:
        return None
    blocks = self._ranges(self.super_start[near_super], self.super_stop[near_super])
    bound = self._gap_lower_bound(self.block_centre[blocks], self.block_half[blocks], r, position)
    near = blocks[bound < 0.0]
    if near.size == 0:
        return None
    cand = self._ranges(self.block_start[near], self.block_stop[near])
    table = self.panel_table[cand]
    cx, cy, cz = table[:, 0], table[:, 1], table[:, 2]
    en = r[0, 0] * cx + r[0, 1] * cy + r[0, 2] * cz + position[0]
    ee = r[1, 0] * cx + r[1, 1] * cy + r[1, 2] * cz + position[1]
    ed = r[2, 0] * cx + r[2, 1] * cy + r[2, 2] * cz + position[2]
    h_vert = ed - bed.depth(en, ee)
    # vertical extent of each panel about its centroid (earth z of the corner offsets)
    r20, r21, r22 = r[2]
    dz0 = table[:, 3] * r20 + table[:, 4] * r21 + table[:, 5] * r22
    dz1 = table[:, 6] * r20 + table[:, 7] * r21 + table[:, 8] * r22
    dz2 = table[:, 9] * r20 + table[:, 10] * r21 + table[:, 11] * r22
    h_low = h_vert + np.maximum(np.maximum(dz0, dz1), dz2)  # deepest corner below the bed
    sel = np.flatnonzero(h_low > 0.0)
    if sel.size == 0:
        return None
    idx = cand[sel]
    h_vert = h_vert[sel]
    h_low = h_low[sel]
    # the buried part of each panel, exactly (bed level under the centroid, plane panel):
    # area fraction, body-x/y extent and mean depth; continuous in the pose, and free of
    # the whole-panel overshoot that made the strip widths converge only as O(panel size)
    rows = table[sel].T  # (12, m): centroid x y z, then x y z of the three corner offsets
    corner_h = np.vstack((dz0[sel], dz1[sel], dz2[sel]))
    corner_h += h_vert
    corner_x = rows[3:12:3] + rows[0]
    corner_y = rows[4:12:3] + rows[1]
    buried, x_lo, x_hi, y_lo, y_hi, mean_depth = buried_part(corner_h, corner_x, corner_y)
    # rows R^T n_bed, outward (into water), and the cosine of the bed's inclination
    bed_normal_body, cos_incl = bed.normal_in_body(en[sel], ee[sel], r)
    n = self.normals[idx]
    # cosine between the hull outward normal and the direction into the soil
    into_soil = -(
        n[:, 0] * bed_normal_body[:, 0]
        + n[:, 1] * bed_normal_body[:, 1]
        + n[:, 2] * bed_normal_body[:, 2]
    )
    strips = self.strip[idx]
    change = np.flatnonzero(strips[1:] != strips[:-1]) + 1
    starts = np.concatenate((_ZERO_INDEX, change))
    counts = np.concatenate((change, (strips.size,))) - starts
    width = np.repeat(np.maximum.reduceat(y_hi, starts) - np.minimum.reduceat(y_lo, starts), counts)
    bottom = into_soil >= BOTTOM_CONE_COS
    width_bottom = np.zeros(idx.size)
    if bottom.any():
        width_bottom[bottom] = self._strip_extent(strips[bottom], y_lo[bottom], y_hi[bottom])
    tan_beta = np.sqrt(np.maximum(1.0 - cos_incl * cos_incl, 0.0)) / cos_incl
    # burial depth of each strip (deepest corner, normal to the bed): the drainage path of
    # pore water pushed ahead of a ploughing face to the free soil surface
    burial = np.repeat(np.maximum.reduceat(h_low * cos_incl, starts), counts)
    return {
        "idx": idx,
        # depth below still water of the buried part (bed level + its mean depth below it)
        "depth": ed[sel] - h_vert + mean_depth,
        "h_vert": mean_depth,
        "h_low": h_low,
        "buried": buried,
        "depth_normal": mean_depth * cos_incl,
        "normals": n,
        "width": width,
        "burial": burial,
        "width_bottom": width_bottom,
        "bottom": bottom,
        "into_soil": into_soil,
        "bed_normal_body": bed_normal_body,
        "b_max": float(width.max()),
        "l_max": float(x_hi.max() - x_lo.min()),
        "tan_beta": tan_beta,
    }


def rest_pose(v: float, x: float):
    """The soil model and the pose, velocities and acceleration of the last commit of a run."""
    scenario = load_scenario(EXAMPLE).with_values(
        {
            "ship.initial_surge_velocity": v,
            "seabed.seabed_slope_upper": 1.0 / x,
            "master.direct_coupling": "macro_step",
        }
    )
    seen = {}
    commit = soft_soil.SoftSeabed.commit

    def recording(self, rotation, position, nu, nu_dot, dt):
        seen["soil"] = self
        seen["pose"] = tuple(np.array(a, dtype=float) for a in (rotation, position, nu, nu_dot))
        return commit(self, rotation, position, nu, nu_dot, dt)

    soft_soil.SoftSeabed.commit = recording
    try:
        run_scenario(scenario, direct=True, plots=False)
    finally:
        soft_soil.SoftSeabed.commit = commit
    return seen["soil"], seen["pose"]


def evaluations(soil, pose, calls: int, baseline: bool) -> tuple[float, list]:
    """CPU time per evaluate [ms] and the outputs, geometry recomputed at every call."""
    if baseline:
        soil._contact_at = contact_at_baseline.__get__(soil)
    out = []
    start = time.process_time()
    for _ in range(calls):
        soil._last_pose = None
        out.append(soil.evaluate(*pose))
    cpu = (time.process_time() - start) / calls * 1e3
    if baseline:
        del soil._contact_at
    return cpu, out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--calls", type=int, default=10)
    args = parser.parse_args(argv)
    print(f"load average {os.getloadavg()[0]:.2f}; median of {args.rounds} interleaved rounds")
    print(f"{'case':18s} {'buried':>7s} {'now ms':>8s} {'before ms':>10s} {'before/now':>10s}")
    for v, x in CASES:
        soil, pose = rest_pose(v, x)
        _, now = evaluations(soil, pose, 1, False)
        _, before = evaluations(soil, pose, 1, True)
        for a, b in zip(now[0], before[0]):
            if not np.array_equal(a, b):
                raise SystemExit(f"V {v} 1:{x}: the evaluate now and the baseline differ")
        buried = soil._contact(pose[0], pose[1])["idx"].size
        t_now, t_before = [], []
        for _ in range(args.rounds):
            t_before.append(evaluations(soil, pose, args.calls, True)[0])
            t_now.append(evaluations(soil, pose, args.calls, False)[0])
        ratios = [b / a for a, b in zip(t_now, t_before)]
        print(
            f"V {v:g} m/s 1:{x:<8g} {buried:7d} {statistics.median(t_now):8.2f} "
            f"{statistics.median(t_before):10.2f} {statistics.median(ratios):10.2f}",
            flush=True,
        )
    print(f"load average {os.getloadavg()[0]:.2f}; outputs bit-identical to the baseline")
    return 0


if __name__ == "__main__":
    exit_process(main())
