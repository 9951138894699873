"""``groundsim report`` of a sweep over rock shapes: per shape, the case counts, the breach
probability with its Clopper-Pearson interval and the percentiles of the four damage
quantities, checked against numpy and scipy computed independently from the table; the rank
correlations skip the categorical shape but keep the numeric tip radius; the shapes survive
the table's CSV round trip. Built on a synthetic sweep folder (case records written
directly), plus one real two-case sweep."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from groundsim.orchestrator.sweeps.design import load_sweep
from groundsim.orchestrator.sweeps.report import (
    by_category_figure_name,
    clopper_pearson,
    make_report,
    summarize_by_category,
)
from groundsim.orchestrator.sweeps.runner import run_sweep
from groundsim.orchestrator.sweeps.store import (
    SWEEP_FILE,
    TABLE_COLUMNS,
    build_table,
    read_table,
    write_case,
)
from scipy.stats import binomtest, spearmanr
from support.sweep_helpers import write_sweep

KEY = "seabed.rock_shape"
SHAPES = ["cone", "paraboloid", "truncated_cone", "ridge"]
RADII = [0.5, 1.0, 1.5, 2.0, 2.5]
QUANTITIES = {  # summary key -> (report label, scale to the unit shown)
    "damage_length": ("damage length [m]", 1.0),
    "damage_width": ("damage width [m]", 1.0),
    "max_penetration": ("max. penetration [m]", 1.0),
    "dissipated_energy": ("dissipated energy [MJ]", 1e-6),
}
GRID = (
    "[grid]\n"
    '"seabed.rock_shape" = ["cone", "paraboloid", "truncated_cone", "ridge"]\n'
    '"seabed.rock_tip_radius" = [0.5, 1.0, 1.5, 2.0, 2.5]\n'
)


def _synthetic_sweep(tmp_path):
    """A 4 x 5 grid folder: cone and ridge complete (ridge breaching at the 3 smallest
    radii), paraboloid with one failed and one invalid case, truncated_cone all failed."""
    sweep = load_sweep(write_sweep(tmp_path, GRID))
    out = tmp_path / "out"
    out.mkdir()
    meta = {"fingerprint": sweep.fingerprint(), "mode": "direct", "definition": sweep.definition()}
    (out / SWEEP_FILE).write_text(json.dumps(meta))
    rng = np.random.default_rng(11)
    for case in sweep.cases():
        shape, radius = case.inputs[KEY], case.inputs["seabed.rock_tip_radius"]
        status, error, summary = "complete", None, None
        if shape == "truncated_cone" or (shape == "paraboloid" and radius == 1.0):
            status, error = "failed", "FMU Seabed: fmi2DoStep failed (error) at t = 1 s"
        elif shape == "paraboloid" and radius == 2.0:
            status, error = "invalid", "rock.toml: seabed.rock_tip_radius = 2.0 is invalid: x"
        else:
            summary = {
                "damage_length": float(rng.uniform(20.0, 80.0) * radius),
                "damage_width": float(rng.uniform(1.0, 15.0)),
                "max_penetration": float(rng.uniform(0.5, 3.0)),
                "dissipated_energy": float(rng.uniform(5e7, 4e8)),
                "inner_bottom_breached": bool(shape == "ridge" and radius <= 1.5),
            }
        record = {
            "case_id": case.case_id,
            "index": case.index,
            "inputs": case.inputs,
            "status": status,
            "error": error,
            "attempts": 1,
            "summary": summary,
            "code_version": "v1",
        }
        write_case(out, record, {})
    return sweep, out


def _table(md: str, first_line: str) -> list[list[str]]:
    """The cells of the markdown table that follows the line ``first_line``."""
    lines = md.splitlines()
    start = lines.index(first_line)
    while not lines[start].startswith("|"):
        start += 1
    rows = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows


def _stats_cells(x: np.ndarray) -> list[str]:
    p5, p50, p95 = np.percentile(x, [5, 50, 95])
    std = x.std(ddof=1) if len(x) > 1 else 0.0
    return [f"{v:.4g}" for v in (x.mean(), std, x.min(), p5, p50, p95, x.max())]


def test_per_shape_counts_breach_intervals_and_percentiles_equal_numpy(tmp_path) -> None:
    _, out = _synthetic_sweep(tmp_path)
    md = make_report(out).read_text()
    _, rows = read_table(out / "table.csv")
    assert len(rows) == 20
    assert "## By `seabed.rock_shape`" in md

    counts = _table(md, "## By `seabed.rock_shape`")
    assert [r[0] for r in counts] == SHAPES  # the sweep file's order
    for cells in counts:
        shape = cells[0]
        mine = [r for r in rows if r[KEY] == shape]
        done = [r for r in mine if r["status"] == "complete"]
        k = sum(r["inner_bottom_breached"] for r in done)
        assert cells[1:7] == [
            str(len(mine)),
            str(len(done)),
            str(sum(r["status"] == "failed" for r in mine)),
            str(sum(r["status"] == "invalid" for r in mine)),
            str(k),
            f"{k / len(done):.4g}" if done else "–",
        ]
        if done:
            ci = binomtest(k, len(done)).proportion_ci(0.95, method="exact")
            assert cells[7] == f"[{ci.low:.4g}, {ci.high:.4g}]"
        else:
            assert cells[7] == "–"
    assert counts[3][1:6] == ["5", "5", "0", "0", "3"]  # ridge: 3 of 5 breach
    assert counts[1][1:5] == ["5", "3", "1", "1"]  # paraboloid: 3 complete, 1 failed, 1 invalid

    for q, (label, scale) in QUANTITIES.items():
        table = _table(md, f"{label}:")
        assert [r[0] for r in table] == SHAPES
        for cells in table:
            x = np.array(
                [r[q] for r in rows if r[KEY] == cells[0] and r["status"] == "complete"], float
            )
            assert cells[1] == str(len(x))
            if len(x):
                assert cells[2:] == _stats_cells(x * scale), (q, cells[0])
            else:
                assert cells[2:] == ["–"] * 7


def test_summaries_per_shape_equal_numpy_and_clopper_pearson(tmp_path) -> None:
    _, out = _synthetic_sweep(tmp_path)
    build_table(out)
    _, rows = read_table(out / "table.csv")
    summaries = summarize_by_category(rows, KEY, SHAPES, confidence=0.9)
    assert [s.category for s in summaries] == SHAPES
    for s in summaries:
        done = [r for r in rows if r[KEY] == s.category and r["status"] == "complete"]
        assert s.complete == len(done)
        if not done:
            assert s.breach_interval is None and s.breach_probability is None
            assert all(v is None for v in s.statistics.values())
            continue
        k = sum(r["inner_bottom_breached"] for r in done)
        assert s.breached == k and s.breach_interval == clopper_pearson(k, len(done), 0.9)
        for q in QUANTITIES:
            x = np.array([r[q] for r in done], float)
            stats = s.statistics[q]
            assert stats["median"] == pytest.approx(np.median(x), rel=1e-12)
            assert stats["p5"] == pytest.approx(np.percentile(x, 5), rel=1e-12)
            assert stats["p95"] == pytest.approx(np.percentile(x, 95), rel=1e-12)
            assert stats["mean"] == pytest.approx(x.mean(), rel=1e-12)


def test_rank_correlations_skip_the_shape_and_keep_the_tip_radius(tmp_path) -> None:
    _, out = _synthetic_sweep(tmp_path)
    md = make_report(out).read_text()
    _, rows = read_table(out / "table.csv")
    done = [r for r in rows if r["status"] == "complete"]
    pooled = _table(md, "Spearman rank correlations:")
    assert [r[0] for r in pooled] == ["`seabed.rock_tip_radius`"]
    radius = np.array([r["seabed.rock_tip_radius"] for r in done])
    length = np.array([r["damage_length"] for r in done])
    assert pooled[0][1] == f"{spearmanr(radius, length).statistic:+.2f}"
    assert "`seabed.rock_shape` is categorical: it has no rank correlation" in md

    within = _table(
        md,
        next(
            line for line in md.splitlines() if line.startswith("Spearman rank correlations within")
        ),
    )
    ridge = [r for r in done if r[KEY] == "ridge"]
    rho = spearmanr(
        [r["seabed.rock_tip_radius"] for r in ridge], [r["damage_length"] for r in ridge]
    )
    row = next(r for r in within if r[0] == "ridge")
    assert row[1] == "`seabed.rock_tip_radius`" and row[2] == f"{rho.statistic:+.2f}"
    assert next(r for r in within if r[0] == "truncated_cone")[2:] == ["–"] * 4  # no case

    figure = out / by_category_figure_name(KEY)
    assert figure.name == "report_by_seabed.rock_shape.png"
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and figure.stat().st_size > 10_000
    assert f"![by {KEY}]({figure.name})" in md
    assert (out / "report_scatter.png").stat().st_size > 10_000


def test_text_columns_stay_text_through_the_csv(tmp_path) -> None:
    """Categories that look like numbers or booleans come back as the strings they were,
    because table_columns.json records the column as text; without it they would not."""
    out = tmp_path / "out"
    labels = ["1", "nan", "True", "cone"]
    for i, label in enumerate(labels):
        record = {
            "case_id": f"case_{i:05d}",
            "index": i,
            "inputs": {"fmu[0].label": label, "seabed.rock_tip_radius": float(i)},
            "status": "complete",
            "summary": {"damage_length": 1.0 + i},
        }
        write_case(out, record, {})
    build_table(out)
    types = json.loads((out / TABLE_COLUMNS).read_text())["columns"]
    assert types["fmu[0].label"] == "text" and types["seabed.rock_tip_radius"] == "number"
    _, rows = read_table(out / "table.csv")
    assert [r["fmu[0].label"] for r in rows] == labels
    assert [r["seabed.rock_tip_radius"] for r in rows] == [0.0, 1.0, 2.0, 3.0]
    (out / TABLE_COLUMNS).unlink()  # a table without the record: cells parsed one by one
    _, rows = read_table(out / "table.csv")
    assert [r["fmu[0].label"] for r in rows][:3] != labels[:3]


def test_a_real_two_shape_sweep_reports_each_shape(tmp_path) -> None:
    body = (
        '[set]\n"master.end_time" = 8.0\n"master.output_interval" = 0.5\n'
        '[grid]\n"seabed.rock_shape" = ["cone", "ridge"]\n'
    )
    out = tmp_path / "out"
    outcome = run_sweep(write_sweep(tmp_path, body), out, workers=0, direct=True, timeseries=False)
    assert outcome.complete == 2
    md = make_report(out).read_text()
    counts = _table(md, "## By `seabed.rock_shape`")
    assert [(r[0], r[1], r[2]) for r in counts] == [("cone", "1", "1"), ("ridge", "1", "1")]
    _, rows = read_table(out / "table.csv")
    width = {r[KEY]: r["damage_width"] for r in rows}
    # a ridge crest of 10 m across the track tears a wider bottom than the cone's point
    assert width["ridge"] > 2 * width["cone"] > 0
    table = _table(md, "damage width [m]:")
    assert [r[4] for r in table] == [f"{width['cone']:.4g}", f"{width['ridge']:.4g}"]
    assert (out / "report_by_seabed.rock_shape.png").is_file()
    for cells in counts:  # one complete case each: an interval, not "–"
        assert re.fullmatch(r"\[[0-9.]+, [0-9.]+\]", cells[7]), cells
