"""``groundsim report DIR``: what a sweep says about damage and breach.

Reads the sweep table (rebuilt from the case folders first, so it is never stale) and writes
into DIR:

- ``report_histograms.png``: distributions of damage length, damage width, maximum
  penetration and dissipated energy over the complete cases;
- ``report_scatter.png``: each of these against each varied input, breached cases marked;
- ``report_by_<key>.png``: for each categorical varied input (strings, e.g.
  ``seabed.rock_shape``), box plots of the four quantities per category;
- ``report.md``: counts, the breach probability with its exact (Clopper-Pearson) confidence
  interval, percentiles of the four quantities, Spearman rank correlations with the numeric
  varied inputs, per category of each categorical input the counts, breach probability,
  percentiles and within-category correlations, and every case that did not complete with
  its error.

The breach probability is the fraction of complete cases with ``inner_bottom_breached``; its
interval is Clopper-Pearson (the beta-quantile inversion of the binomial test), which keeps at
least the nominal coverage for every n and stays meaningful with no breach at all (k = 0),
the usual case in grounding studies. It is conditional on the sweep's input distributions;
failed and invalid cases are not in it (the report lists how many there are).
"""

from __future__ import annotations

import io
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from groundsim.orchestrator.results.files import atomic_write_bytes, atomic_write_text
from groundsim.orchestrator.results.run_result import COMPLETE
from groundsim.orchestrator.sweeps.store import (
    FAILED,
    INVALID,
    build_table,
    read_records,
    read_sweep_meta,
    read_table,
)

#: summary key -> (label, unit shown, scale from SI to the unit shown)
QUANTITIES = {
    "damage_length": ("damage length", "m", 1.0),
    "damage_width": ("damage width", "m", 1.0),
    "max_penetration": ("max. penetration", "m", 1.0),
    "dissipated_energy": ("dissipated energy", "MJ", 1e-6),
}
BREACH_KEY = "inner_bottom_breached"
#: the statistics of each quantity in the tables: name -> column heading
STATISTICS = {
    "mean": "mean",
    "std": "std",
    "min": "min",
    "p5": "5 %",
    "median": "median",
    "p95": "95 %",
    "max": "max",
}


def clopper_pearson(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Exact two-sided confidence interval of a binomial proportion k/n (Clopper & Pearson
    1934): lower = Beta^-1(a/2; k, n-k+1), upper = Beta^-1(1-a/2; k+1, n-k), a = 1-confidence,
    with lower = 0 at k = 0 and upper = 1 at k = n."""
    from scipy.stats import beta

    if not (0 < confidence < 1):
        raise ValueError(f"confidence = {confidence!r} is invalid; allowed: (0, 1)")
    if n < 1 or not (0 <= k <= n):
        raise ValueError(f"need 0 <= k <= n and n >= 1, got k = {k}, n = {n}")
    a = 1.0 - confidence
    lower = 0.0 if k == 0 else float(beta.ppf(a / 2, k, n - k + 1))
    upper = 1.0 if k == n else float(beta.ppf(1 - a / 2, k + 1, n - k))
    return lower, upper


def _numeric(values: Sequence[Any]) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _save(fig: Any, path: Path) -> Path:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    atomic_write_bytes(path, buf.getvalue())
    return path


def _histograms(rows: list[dict[str, Any]], path: Path) -> Path:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 7), layout="constrained")
    axes = fig.subplots(2, 2).ravel()
    for ax, (key, (label, unit, scale)) in zip(axes, QUANTITIES.items()):
        x = np.array([r[key] for r in rows if isinstance(r.get(key), (int, float))], float)
        if len(x):
            ax.hist(x * scale, bins=min(30, max(5, int(math.sqrt(len(x))))), color="tab:blue")
            ax.axvline(float(np.median(x)) * scale, color="k", ls="--", lw=1, label="median")
            ax.legend(loc="upper right")
        ax.set_xlabel(f"{label} [{unit}]")
        ax.set_ylabel("cases")
    fig.suptitle(f"Distributions over {len(rows)} complete cases")
    return _save(fig, path)


def _axis_values(
    values: list[Any], order: Sequence[str] = ()
) -> tuple[np.ndarray, list[str] | None]:
    """Plot positions of an input's values (categories -> 0, 1, ... with labels, in
    ``order`` first, then any others sorted)."""
    if _numeric(values):
        return np.array(values, float), None
    cats = list(order) + sorted({str(v) for v in values} - set(order))
    return np.array([cats.index(str(v)) for v in values], float), cats


def _scatter(
    rows: list[dict[str, Any]],
    inputs: list[str],
    path: Path,
    categories: Mapping[str, Sequence[str]] | None = None,
) -> Path:
    from matplotlib.figure import Figure

    n_in = max(1, len(inputs))
    fig = Figure(figsize=(3.2 * len(QUANTITIES), 2.6 * n_in + 0.6), layout="constrained")
    axes = np.array(fig.subplots(n_in, len(QUANTITIES), squeeze=False))
    breached = np.array([bool(r.get(BREACH_KEY)) for r in rows])
    for i, key in enumerate(inputs or [None]):
        for j, (q, (label, unit, scale)) in enumerate(QUANTITIES.items()):
            ax = axes[i, j]
            if key is None:
                ax.set_visible(False)
                continue
            x, cats = _axis_values([r.get(key) for r in rows], (categories or {}).get(key, ()))
            y = np.array([r.get(q) if r.get(q) is not None else np.nan for r in rows], float)
            ax.scatter(x[~breached], y[~breached] * scale, s=10, c="tab:blue", label="intact")
            if breached.any():
                ax.scatter(
                    x[breached],
                    y[breached] * scale,
                    s=14,
                    c="tab:red",
                    marker="x",
                    label="inner bottom breached",
                )
            if cats is not None:
                ax.set_xticks(range(len(cats)), cats, rotation=30, ha="right")
            ax.set_xlabel(key)
            ax.set_ylabel(f"{label} [{unit}]")
    if breached.any():
        axes[0, 0].legend(fontsize=7)
    fig.suptitle("Dependence on the varied inputs")
    return _save(fig, path)


def quantity_values(rows: Sequence[Mapping[str, Any]], key: str) -> np.ndarray:
    """The numeric values of summary ``key`` over ``rows`` (SI units; rows without one left
    out)."""
    values = [r.get(key) for r in rows]
    return np.array(
        [v for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)], float
    )


def quantity_statistics(x: np.ndarray) -> dict[str, float] | None:
    """The ``STATISTICS`` of the values ``x`` (percentiles by numpy's default linear
    interpolation, sample standard deviation, 0 for a single value); None without values."""
    x = np.asarray(x, float)
    if not len(x):
        return None
    p5, p50, p95 = np.percentile(x, [5, 50, 95])
    return {
        "mean": float(x.mean()),
        "std": float(x.std(ddof=1)) if len(x) > 1 else 0.0,
        "min": float(x.min()),
        "p5": float(p5),
        "median": float(p50),
        "p95": float(p95),
        "max": float(x.max()),
    }


def _stat_cells(stats: Mapping[str, float] | None, scale: float) -> str:
    if stats is None:
        return " | ".join("–" for _ in STATISTICS)
    return " | ".join(f"{stats[s] * scale:.4g}" for s in STATISTICS)


def _stats_table(rows: list[dict[str, Any]]) -> list[str]:
    lines = [
        "| quantity | " + " | ".join(STATISTICS.values()) + " |",
        "|---|" + "---|" * len(STATISTICS),
    ]
    for key, (label, unit, scale) in QUANTITIES.items():
        stats = quantity_statistics(quantity_values(rows, key))
        lines.append(f"| {label} [{unit}] | {_stat_cells(stats, scale)} |")
    return lines


def _spearman_cells(rows: Sequence[Mapping[str, Any]], key: str) -> list[str]:
    """Spearman's rank correlation of each quantity with input ``key`` over ``rows`` ("–"
    with fewer than 3 values or no spread)."""
    from scipy.stats import spearmanr

    x = np.array([r[key] for r in rows], float)
    cells = []
    for q in QUANTITIES:
        y = np.array([r.get(q) if r.get(q) is not None else np.nan for r in rows], float)
        ok = np.isfinite(y) & np.isfinite(x)
        if ok.sum() < 3 or np.ptp(x[ok]) == 0 or np.ptp(y[ok]) == 0:
            cells.append("–")
        else:
            cells.append(f"{spearmanr(x[ok], y[ok]).statistic:+.2f}")
    return cells


def _correlations(
    rows: list[dict[str, Any]], inputs: list[str], categorical: list[str]
) -> list[str]:
    numeric = [k for k in inputs if k not in categorical and _numeric([r.get(k) for r in rows])]
    lines = []
    if not numeric or len(rows) < 3:
        lines.append("(needs at least 3 complete cases and a numeric varied input)")
    else:
        head = "| input | " + " | ".join(label for label, _, _ in QUANTITIES.values()) + " |"
        lines += [head, "|---|" + "---|" * len(QUANTITIES)]
        for k in numeric:
            lines.append(f"| `{k}` | " + " | ".join(_spearman_cells(rows, k)) + " |")
    for k in categorical:
        lines += [
            "",
            f"`{k}` is categorical: it has no rank correlation; its values are compared in "
            f'the section "By `{k}`" below.',
        ]
    return lines


# --- categorical inputs ------------------------------------------------------------------------
def categorical_inputs(rows: Sequence[Mapping[str, Any]], inputs: Sequence[str]) -> list[str]:
    """The varied inputs whose values are strings (categories such as ``seabed.rock_shape``)."""
    out = []
    for key in inputs:
        values = [r.get(key) for r in rows if r.get(key) is not None]
        if values and all(isinstance(v, str) for v in values):
            out.append(key)
    return out


def declared_categories(
    definition: Mapping[str, Any], key: str, rows: Sequence[Mapping[str, Any]] = ()
) -> list[str]:
    """The categories of input ``key`` in the order the sweep file lists them ([list], [grid]
    or a discrete distribution's ``values``), then any other value in ``rows`` (sorted)."""
    declared: list[Any] = []
    for section in ("list", "grid"):
        declared += list((definition.get(section) or {}).get(key, []))
    sampled = (definition.get("sample") or {}).get(key) or {}
    declared += list(sampled.get("values", []))
    out: list[str] = []
    for v in declared:
        if isinstance(v, str) and v not in out:
            out.append(v)
    seen = sorted({r.get(key) for r in rows if isinstance(r.get(key), str)} - set(out))
    return out + seen


@dataclass(frozen=True)
class CategorySummary:
    """What the cases of one category of a categorical input gave."""

    category: str
    recorded: int  #: cases of this category with a record (any status)
    complete: int
    failed: int
    invalid: int
    breached: int  #: complete cases with the inner bottom breached
    #: the Clopper-Pearson interval of breached / complete; None without complete cases
    breach_interval: tuple[float, float] | None
    #: quantity (``QUANTITIES`` key) -> ``quantity_statistics`` in SI units, None without values
    statistics: dict[str, dict[str, float] | None]

    @property
    def breach_probability(self) -> float | None:
        return self.breached / self.complete if self.complete else None


def summarize_by_category(
    rows: Sequence[Mapping[str, Any]],
    key: str,
    categories: Sequence[str],
    confidence: float = 0.95,
) -> list[CategorySummary]:
    """One ``CategorySummary`` per category of input ``key`` over the table ``rows`` (every
    status; the statistics and the breach probability over the complete ones)."""
    out = []
    for category in categories:
        mine = [r for r in rows if r.get(key) == category]
        done = [r for r in mine if r.get("status") == COMPLETE]
        k = sum(bool(r.get(BREACH_KEY)) for r in done)
        out.append(
            CategorySummary(
                category=category,
                recorded=len(mine),
                complete=len(done),
                failed=sum(r.get("status") == FAILED for r in mine),
                invalid=sum(r.get("status") == INVALID for r in mine),
                breached=k,
                breach_interval=clopper_pearson(k, len(done), confidence) if done else None,
                statistics={q: quantity_statistics(quantity_values(done, q)) for q in QUANTITIES},
            )
        )
    return out


def by_category_figure_name(key: str) -> str:
    """``report_by_<key>.png``, the key's characters other than letters, digits, ``.``, ``_``
    and ``-`` replaced by ``_`` (``fmu[1].x`` -> ``report_by_fmu_1_.x.png``)."""
    return "report_by_" + re.sub(r"[^A-Za-z0-9._-]", "_", key) + ".png"


def _cell_text(text: str) -> str:
    return text.replace("|", "\\|")


def _by_category_figure(
    rows: list[dict[str, Any]], key: str, categories: list[str], path: Path
) -> Path:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(max(8.0, 1.6 * len(categories) + 4.0), 7), layout="constrained")
    axes = fig.subplots(2, 2).ravel()
    positions = np.arange(1, len(categories) + 1)
    for ax, (q, (label, unit, scale)) in zip(axes, QUANTITIES.items()):
        groups = [[r for r in rows if r.get(key) == c] for c in categories]
        data = [quantity_values(g, q) * scale for g in groups]
        filled = [i for i, x in enumerate(data) if len(x)]
        if filled:
            ax.boxplot(
                [data[i] for i in filled],
                positions=positions[filled],
                widths=0.5,
                showfliers=False,
                medianprops={"color": "k"},
            )
        for i, g in enumerate(groups):  # every case, breached ones marked
            y = np.array([r.get(q) if r.get(q) is not None else np.nan for r in g], float)
            hit = np.array([bool(r.get(BREACH_KEY)) for r in g], bool)
            x = np.full(len(g), positions[i], float)
            ax.scatter(x[~hit], y[~hit] * scale, s=12, c="tab:blue", zorder=3)
            if hit.any():
                ax.scatter(x[hit], y[hit] * scale, s=16, c="tab:red", marker="x", zorder=3)
        ax.set_xticks(positions, categories)
        ax.set_xlim(0.4, len(categories) + 0.6)
        ax.set_xlabel(key)
        ax.set_ylabel(f"{label} [{unit}]")
    fig.suptitle(
        f"By {key} over {len(rows)} complete cases (blue: intact, red x: inner bottom breached)"
    )
    return _save(fig, path)


def _by_category_section(
    rows: list[dict[str, Any]],
    done: list[dict[str, Any]],
    key: str,
    categories: list[str],
    numeric_inputs: list[str],
    confidence: float,
    figure: Path,
) -> list[str]:
    summaries = summarize_by_category(rows, key, categories, confidence)
    level = f"{100 * confidence:g} %"
    lines = [
        f"## By `{key}`",
        "",
        f"`{key}` is categorical. Per value: the recorded cases, the breach probability over "
        f"the complete ones with its {level} Clopper-Pearson interval, and the four quantities "
        "over the complete ones.",
        "",
        f"| `{key}` | cases | complete | failed | invalid | breached | breach probability "
        f"| {level} interval |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for c in summaries:
        if c.breach_interval is None:
            p, ci = "–", "–"
        else:
            p = f"{c.breach_probability:.4g}"
            ci = f"[{c.breach_interval[0]:.4g}, {c.breach_interval[1]:.4g}]"
        lines.append(
            f"| {_cell_text(c.category)} | {c.recorded} | {c.complete} | {c.failed} | "
            f"{c.invalid} | {c.breached} | {p} | {ci} |"
        )
    for q, (label, unit, scale) in QUANTITIES.items():
        lines += [
            "",
            f"{label} [{unit}]:",
            "",
            f"| `{key}` | n | " + " | ".join(STATISTICS.values()) + " |",
            "|---|---|" + "---|" * len(STATISTICS),
        ]
        for c in summaries:
            n = len(quantity_values([r for r in done if r.get(key) == c.category], q))
            lines.append(
                f"| {_cell_text(c.category)} | {n} | {_stat_cells(c.statistics[q], scale)} |"
            )
    if numeric_inputs:
        head = f"| `{key}` | input | " + " | ".join(lb for lb, _, _ in QUANTITIES.values())
        lines += [
            "",
            f"Spearman rank correlations within each value of `{key}` (the pooled ones above "
            "mix the categories):",
            "",
            head + " |",
            "|---|---|" + "---|" * len(QUANTITIES),
        ]
        for c in categories:
            mine = [r for r in done if r.get(key) == c]
            for k in numeric_inputs:
                cells = _spearman_cells(mine, k)
                lines.append(f"| {_cell_text(c)} | `{k}` | " + " | ".join(cells) + " |")
    lines += ["", f"![by {key}]({figure.name})", ""]
    return lines


def make_report(out_dir: Path | str, *, confidence: float = 0.95) -> Path:
    """Write the plots and ``report.md`` into the sweep folder ``out_dir``; returns the .md."""
    out = Path(out_dir)
    meta = read_sweep_meta(out)
    if meta is None:
        raise FileNotFoundError(f"{out} is not a sweep folder: no sweep.json")
    if not (0 < confidence < 1):
        raise ValueError(f"--confidence {confidence!r} is invalid; allowed: (0, 1)")
    table = build_table(out)
    _, rows = read_table(table)
    definition = meta.get("definition", {})
    inputs = list(definition.get("varied_keys", []))
    n_cases = int(definition.get("cases", len(rows)))
    done = [r for r in rows if r["status"] == COMPLETE]
    not_done = [r for r in rows if r["status"] != COMPLETE]
    counts = {s: sum(r["status"] == s for r in rows) for s in ("complete", "failed", "invalid")}
    missing = n_cases - len(rows)
    versions = {r.get("code_version") for r in read_records(out).values() if r.get("attempts")}
    versions.discard(None)

    categorical = categorical_inputs(rows, inputs)
    categories = {key: declared_categories(definition, key, rows) for key in categorical}
    hist = _histograms(done, out / "report_histograms.png")
    scatter = _scatter(done, inputs, out / "report_scatter.png", categories)
    numeric_inputs = [
        k for k in inputs if k not in categorical and _numeric([r.get(k) for r in done])
    ]
    by_category = []
    for key in categorical:
        figure = _by_category_figure(done, key, categories[key], out / by_category_figure_name(key))
        by_category += _by_category_section(
            rows, done, key, categories[key], numeric_inputs, confidence, figure
        )

    lines = [f"# Sweep report: {definition.get('title', out.name)}", ""]
    lines += [
        f"- folder: `{out}`; base scenario: `{definition.get('base')}`; mode: {meta.get('mode')}",
        f"- design: {definition.get('design')}, seed {definition.get('seed')}; varied: "
        + (", ".join(f"`{k}`" for k in inputs) or "nothing"),
        f"- cases: {n_cases}; complete {counts['complete']}, failed {counts['failed']}, "
        f"invalid {counts['invalid']}, not run yet {missing}",
    ]
    if len(versions) > 1:
        lines.append(
            f"- **warning**: the cases were computed by {len(versions)} different versions of "
            f"the physics code ({', '.join(sorted(versions))}): the sweep was resumed after a "
            "code change; rerun it into a new folder for consistent results"
        )
    lines += [
        "",
        "## Inner-bottom breach",
        "",
    ]
    if done:
        k = sum(bool(r.get(BREACH_KEY)) for r in done)
        n = len(done)
        lo, hi = clopper_pearson(k, n, confidence)
        lines += [
            f"{k} of {n} complete cases breach the inner bottom: probability {k / n:.4g}, "
            f"{100 * confidence:g} % Clopper-Pearson (exact binomial) interval "
            f"[{lo:.4g}, {hi:.4g}].",
            "",
            "The probability is conditional on the sweep's input distributions and counts only "
            "complete cases.",
        ]
    else:
        lines.append("No complete case: no breach probability.")
    lines += ["", "## Damage and energy over the complete cases", "", *_stats_table(done), ""]
    lines += [f"![distributions]({hist.name})", ""]
    lines += ["## Dependence on the varied inputs", "", "Spearman rank correlations:", ""]
    lines += [*_correlations(done, inputs, categorical), "", f"![scatter]({scatter.name})", ""]
    lines += by_category
    if not_done:
        lines += ["## Cases not complete", "", "| case | status | error |", "|---|---|---|"]
        for r in not_done[:200]:
            error = str(r.get("error") or "").replace("|", "\\|")
            lines.append(f"| {r['case']} | {r['status']} | {error[:300]} |")
        if len(not_done) > 200:
            lines.append(f"| … | | {len(not_done) - 200} more in table.csv |")
        lines.append("")
    path = out / "report.md"
    atomic_write_text(path, "\n".join(lines))
    return path


__all__ = [
    "QUANTITIES",
    "STATISTICS",
    "CategorySummary",
    "by_category_figure_name",
    "categorical_inputs",
    "clopper_pearson",
    "declared_categories",
    "make_report",
    "quantity_statistics",
    "quantity_values",
    "summarize_by_category",
]
