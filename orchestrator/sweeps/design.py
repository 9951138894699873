"""Sweep files (TOML): a base scenario and the keys varied over it, expanded into cases.

The format is documented in docs/sweeps.md. In short::

    base = "rock_grounding.toml"        # relative to the sweep file
    title = "..."                       # optional
    seed = 20261212                     # integer >= 0 (required when [sample] is used)
    cases = 200                         # number of sampled cases (with [sample])
    design = "latin-hypercube"          # "random" | "latin-hypercube" | "sobol"

    [set]      # fixed overrides applied to every case
    "master.end_time" = 30.0

    [list]     # zipped fixed lists: case j takes the j-th value of every key
    "ship.initial_surge_velocity" = [3.0, 4.0, 5.0]

    [grid]     # full factorial over every key
    "seabed.rock_east" = [0.0, 5.0, 10.0]
    "seabed.rock_depth" = { start = 8.0, stop = 10.0, num = 3 }

    [sample."ship.initial_surge_velocity"]    # one table per sampled key
    distribution = "uniform"                  # uniform | normal | lognormal | triangular | discrete
    low = 3.0
    high = 7.0

Keys are the dotted key paths of the scenario file (``orchestrator.scenario``). The case set is
the Cartesian product list x grid x sample; case ``i`` = ``(l * G + g) * S + s``. Sampled
values come from the inverse CDF of each distribution applied to a point of the unit cube:

- ``random``: point ``s`` is drawn from ``numpy.random.default_rng([seed, s])``, so it depends
  only on the seed and ``s``;
- ``latin-hypercube`` / ``sobol``: the whole ``S``-point design is drawn from the seed by
  ``scipy.stats.qmc`` (scrambled Sobol); point ``s`` depends on the seed, ``S`` and the order
  of the [sample] keys.

Either way the inputs of case ``i`` never depend on the order in which cases run. Every error
is a ``SweepError`` naming the sweep file, the key, the value and what is allowed.

Limits: a sweep expands to at most ``GROUNDSIM_MAX_SWEEP_CASES`` cases (default 1 000 000),
checked before any case is generated; every distribution must give finite values (positive
for a lognormal) over the whole range of probabilities a design can produce.
"""

from __future__ import annotations

import hashlib
import json
import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from groundsim.orchestrator.limits import environment_limit
from groundsim.orchestrator.scenario import (
    Scenario,
    ScenarioError,
    parse_scenario,
    read_toml,
    set_key_path,
)

SAMPLING_PLANS = ("random", "latin-hypercube", "sobol")
DISTRIBUTIONS = {
    "uniform": ("low", "high"),
    "normal": ("mean", "std", "min", "max"),
    "lognormal": ("mu", "sigma", "mean", "std", "min", "max"),
    "triangular": ("low", "mode", "high"),
    "discrete": ("values", "weights"),
}
TOP_KEYS = ("base", "title", "seed", "cases", "design", "set", "list", "grid", "sample")

#: the environment setting that bounds the number of cases of one sweep, and its default
MAX_CASES_ENV = "GROUNDSIM_MAX_SWEEP_CASES"
DEFAULT_MAX_SWEEP_CASES = 1_000_000
#: memory a design takes before its first case runs: per case (the ``Case`` object, its id
#: and input dict, the runner's plan entry) and per varied key of a case (the unit-cube point,
#: the value and its dict slot); measured with tracemalloc on Python 3.11, 100 000 cases
#: with 1 to 6 keys: 592 bytes + 42 per sampled key (docs/sweeps.md section 7)
CASE_BYTES = 600
KEY_BYTES = 48

#: the probabilities a design produces lie in [U_MIN, U_MAX]: doubles in [0, 1) on a 2**-53
#: grid, with 0 itself moved up to the first step so an unbounded tail never gives -inf
U_MIN = 2.0**-53
U_MAX = 1.0 - 2.0**-53


class SweepError(ValueError):
    """A sweep file that cannot run; the message names file, key, value and what is allowed."""


_MISSING = object()


class _Context:
    def __init__(self, path: Path | None) -> None:
        self.where = str(path) if path else "<sweep>"

    def error(self, key: str, value: Any, allowed: str) -> SweepError:
        if value is _MISSING:
            return SweepError(f"{self.where}: {key}: missing; required: {allowed}")
        return SweepError(f"{self.where}: {key} = {value!r} is invalid; allowed: {allowed}")


def max_sweep_cases() -> int:
    """The most cases one sweep may have: ``GROUNDSIM_MAX_SWEEP_CASES`` (default 1 000 000)."""
    return int(
        environment_limit(
            MAX_CASES_ENV,
            DEFAULT_MAX_SWEEP_CASES,
            SweepError,
            whole=True,
            allowed="a whole number >= 1 (the most cases one sweep may have)",
        )
    )


def design_bytes(n_cases: int, n_keys: int) -> int:
    """Estimated memory of a design of ``n_cases`` cases with ``n_keys`` varied keys."""
    return n_cases * (CASE_BYTES + KEY_BYTES * n_keys)


def _size(n: int) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:.1f} {unit}"
    return f"{n} B"


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _scalar(x: Any) -> bool:
    return isinstance(x, (int, float, str, bool)) and (not isinstance(x, float) or math.isfinite(x))


# --- distributions ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Distribution:
    """A one-dimensional distribution, sampled through its inverse CDF ``ppf(u)``."""

    kind: str
    params: dict[str, Any]

    def ppf(self, u: np.ndarray) -> list[Any]:
        """Values at the probabilities ``u`` (each in [0, 1)): floats, or the discrete values."""
        from scipy import stats

        u = np.asarray(u, dtype=float)
        p = self.params
        if self.kind == "discrete":
            values = p["values"]
            cum = np.cumsum(p["weights"])
            cum = cum / cum[-1]
            idx = np.minimum(np.searchsorted(cum, u, side="right"), len(values) - 1)
            return [values[int(i)] for i in idx]
        u = np.clip(u, U_MIN, U_MAX)
        if self.kind == "uniform":
            x = stats.uniform(loc=p["low"], scale=p["high"] - p["low"]).ppf(u)
        elif self.kind == "triangular":
            width = p["high"] - p["low"]
            c = (p["mode"] - p["low"]) / width
            x = stats.triang(c, loc=p["low"], scale=width).ppf(u)
        elif p.get("min") is None and p.get("max") is None:
            if self.kind == "normal":
                x = stats.norm(loc=p["mean"], scale=p["std"]).ppf(u)
            else:  # lognormal, parameters of ln X
                x = stats.lognorm(s=p["sigma"], scale=math.exp(p["mu"])).ppf(u)
        else:
            # truncated: the standard normal truncated to [a, b] (of X, or of ln X), whose
            # quantiles scipy computes in the far tails too, where mapping u onto
            # [F(min), F(max)] fails (both round to 1.0 beyond about 8 standard deviations)
            lo, hi = p.get("min"), p.get("max")
            if self.kind == "normal":
                loc, scale = p["mean"], p["std"]
            else:
                loc, scale = p["mu"], p["sigma"]
                lo = math.log(lo) if lo is not None and lo > 0 else None
                hi = math.log(hi) if hi is not None else None
            a = -math.inf if lo is None else (lo - loc) / scale
            b = math.inf if hi is None else (hi - loc) / scale
            x = loc + scale * stats.truncnorm(a, b).ppf(u)
            if self.kind == "lognormal":
                x = np.exp(x)
        if p.get("min") is not None:
            x = np.maximum(x, p["min"])
        if p.get("max") is not None:
            x = np.minimum(x, p["max"])
        return [float(v) for v in x]

    def representative(self) -> Any:
        """The median (a value every sweep of this variable should accept)."""
        return self.ppf(np.array([0.5]))[0]


def _parse_distribution(ctx: _Context, key: str, table: Any) -> Distribution:
    where = f"sample.{_q(key)}"
    if not isinstance(table, dict):
        raise ctx.error(where, table, "a table with 'distribution' and its parameters")
    kind = table.get("distribution", _MISSING)
    if kind not in DISTRIBUTIONS:
        raise ctx.error(f"{where}.distribution", kind, ", ".join(DISTRIBUTIONS))
    allowed = DISTRIBUTIONS[kind]
    for name in table:
        if name != "distribution" and name not in allowed:
            raise ctx.error(
                f"{where}.{name}", table[name], f"the parameters of {kind}: {', '.join(allowed)}"
            )
    p: dict[str, Any] = {}

    def number(name: str, *, positive: bool = False, optional: bool = False) -> float | None:
        value = table.get(name, _MISSING)
        if value is _MISSING and optional:
            return None
        if value is _MISSING or not _is_number(value) or (positive and value <= 0):
            raise ctx.error(
                f"{where}.{name}", value, "a finite number" + (" > 0" if positive else "")
            )
        return float(value)

    if kind == "discrete":
        values = table.get("values", _MISSING)
        if not isinstance(values, list) or not values or not all(_scalar(v) for v in values):
            raise ctx.error(f"{where}.values", values, "a non-empty list of numbers or strings")
        weights = table.get("weights", [1.0] * len(values))
        if (
            not isinstance(weights, list)
            or len(weights) != len(values)
            or not all(_is_number(w) and w >= 0 for w in weights)
            or sum(weights) <= 0
        ):
            raise ctx.error(
                f"{where}.weights",
                weights,
                f"{len(values)} numbers >= 0 (one per value), not all zero",
            )
        p = {"values": list(values), "weights": [float(w) for w in weights]}
        return Distribution(kind, p)
    if kind == "uniform":
        p = {"low": number("low"), "high": number("high")}
        if not p["high"] > p["low"]:
            raise ctx.error(f"{where}.high", p["high"], f"a number > low = {p['low']:g}")
        return _checked(ctx, where, table, Distribution(kind, p))
    if kind == "triangular":
        p = {"low": number("low"), "mode": number("mode"), "high": number("high")}
        if not (p["low"] <= p["mode"] <= p["high"] and p["high"] > p["low"]):
            raise ctx.error(
                f"{where}.mode",
                p["mode"],
                f"low <= mode <= high with low < high ({p['low']:g}, {p['high']:g})",
            )
        return _checked(ctx, where, table, Distribution(kind, p))
    if kind == "normal":
        p = {"mean": number("mean"), "std": number("std", positive=True)}
    else:
        has_log = "mu" in table or "sigma" in table
        has_lin = "mean" in table or "std" in table
        if has_log == has_lin:
            raise ctx.error(
                where, table, "lognormal with either mu and sigma (of ln X) or mean and std (of X)"
            )
        if has_log:
            p = {"mu": number("mu"), "sigma": number("sigma", positive=True)}
        else:
            mean, std = number("mean", positive=True), number("std", positive=True)
            assert mean is not None and std is not None
            ratio = std / mean
            if math.isfinite(ratio * ratio):
                s2 = math.log1p(ratio * ratio)
            else:  # (std/mean)² overflows: ln(1 + r²) = 2 ln r to double precision
                s2 = 2.0 * (math.log(std) - math.log(mean))
            p = {"mu": math.log(mean) - 0.5 * s2, "sigma": math.sqrt(s2)}
    p["min"] = number("min", optional=True)
    p["max"] = number("max", optional=True)
    if p["min"] is not None and p["max"] is not None and not p["max"] > p["min"]:
        raise ctx.error(f"{where}.max", p["max"], f"a number > min = {p['min']:g}")
    if kind == "lognormal" and p["max"] is not None and p["max"] <= 0:
        raise ctx.error(f"{where}.max", p["max"], "a number > 0 (lognormal values are positive)")
    return _checked(ctx, where, table, Distribution(kind, p))


def _checked(
    ctx: _Context, where: str, table: Mapping[str, Any], dist: Distribution
) -> Distribution:
    """Every probability a design can give must map to a finite value (positive for a
    lognormal): parameters that are finite each can still overflow together (a lognormal
    with sigma = 1000, a uniform from -1e308 to 1e308), or leave sigma = 0 (std/mean below
    1e-154), which would give inf, nan or 0 for some or all cases."""
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            q = dist.ppf(np.array([U_MIN, 0.5, U_MAX]))
        except (ArithmeticError, ValueError):  # math.exp(mu) overflowing, say
            q = [math.nan] * 3
    ok = all(math.isfinite(v) for v in q) and q[0] <= q[1] <= q[2]
    if dist.kind == "lognormal":
        ok = ok and q[0] > 0 and dist.params["sigma"] > 0
    if not ok:
        given = {k: v for k, v in table.items() if k != "distribution"}
        of_ln = ""
        if dist.kind == "lognormal":
            of_ln = f" (of ln X: mu = {dist.params['mu']!r}, sigma = {dist.params['sigma']!r})"
        raise ctx.error(
            where,
            given,
            f"{dist.kind} parameters whose values are finite doubles"
            + (" > 0" if dist.kind == "lognormal" else "")
            + f" for every probability in [2**-53, 1 - 2**-53]; these{of_ln} give {q[0]!r} at"
            f" 2**-53, {q[1]!r} at 0.5 and {q[2]!r} at 1 - 2**-53",
        )
    return dist


def _q(key: str) -> str:
    """A dotted scenario key as it is written in the sweep file (quoted)."""
    return f'"{key}"'


# --- the sweep -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Case:
    """One case: its index, its id (the folder name) and the varied inputs (key -> value)."""

    index: int
    case_id: str
    inputs: dict[str, Any]


@dataclass
class Sweep:
    """A validated sweep definition; ``cases()`` expands it."""

    path: Path | None
    base_path: Path
    base_data: dict[str, Any]
    title: str
    seed: int | None
    design: str
    n_sample: int
    set_values: dict[str, Any] = field(default_factory=dict)
    list_values: dict[str, list[Any]] = field(default_factory=dict)
    grid_axes: dict[str, list[Any]] = field(default_factory=dict)
    sample_vars: dict[str, Distribution] = field(default_factory=dict)

    @property
    def varied_keys(self) -> list[str]:
        """Every varied key, in the order list, grid, sample (the table's input columns)."""
        return [*self.list_values, *self.grid_axes, *self.sample_vars]

    @property
    def n_list(self) -> int:
        return len(next(iter(self.list_values.values()))) if self.list_values else 1

    @property
    def n_grid(self) -> int:
        return math.prod(len(v) for v in self.grid_axes.values())

    @property
    def n_cases(self) -> int:
        return self.n_list * self.n_grid * (self.n_sample if self.sample_vars else 1)

    def case_id(self, index: int) -> str:
        return f"case_{index:0{max(5, len(str(self.n_cases - 1)))}d}"

    def design_points(self) -> np.ndarray:
        """The (S, d) unit-cube design of the sampled keys (rows = sample index)."""
        d = len(self.sample_vars)
        if d == 0:
            return np.zeros((1, 0))
        n = self.n_sample
        if self.design == "random":
            return np.array([np.random.default_rng([self.seed, s]).random(d) for s in range(n)])
        from scipy.stats import qmc

        rng = np.random.default_rng(self.seed)
        if self.design == "latin-hypercube":
            engine = _qmc_engine(qmc.LatinHypercube, d, rng)
            return engine.random(n)
        engine = _qmc_engine(qmc.Sobol, d, rng, scramble=True)
        with warnings.catch_warnings():  # n need not be a power of 2 (docs/sweeps.md)
            warnings.simplefilter("ignore", UserWarning)
            return engine.random(n)

    def cases(self) -> list[Case]:
        """Every case, in index order."""
        points = self.design_points()
        sampled = {
            key: dist.ppf(points[:, k]) for k, (key, dist) in enumerate(self.sample_vars.items())
        }
        grid_keys = list(self.grid_axes)
        grid_shape = [len(self.grid_axes[k]) for k in grid_keys]
        n_s = self.n_sample if self.sample_vars else 1
        out = []
        for i in range(self.n_cases):
            rest, s = divmod(i, n_s)
            l_idx, g = divmod(rest, self.n_grid)
            inputs: dict[str, Any] = {k: v[l_idx] for k, v in self.list_values.items()}
            if grid_keys:
                for k, j in zip(grid_keys, np.unravel_index(g, grid_shape)):
                    inputs[k] = self.grid_axes[k][int(j)]
            for k, values in sampled.items():
                inputs[k] = values[s]
            out.append(Case(i, self.case_id(i), inputs))
        return out

    def scenario_data(self, case: Case) -> dict[str, Any]:
        """The scenario data (TOML mapping) of ``case``: base + [set] + the case's inputs."""
        import copy

        data = copy.deepcopy(self.base_data)
        for key, value in {**self.set_values, **case.inputs}.items():
            set_key_path(data, key, value)
        return data

    def scenario(self, case: Case) -> Scenario:
        """The validated scenario of ``case`` (raises ``ScenarioError``)."""
        return parse_scenario(self.scenario_data(case), self.base_path)

    def definition(self) -> dict[str, Any]:
        """A JSON-safe record of everything that determines the cases (``sweep.json``)."""
        return {
            "title": self.title,
            "sweep_file": str(self.path) if self.path else None,
            "base": str(self.base_path),
            "seed": self.seed,
            "design": self.design,
            "cases": self.n_cases,
            "sampled_cases": self.n_sample if self.sample_vars else None,
            "set": self.set_values,
            "list": self.list_values,
            "grid": self.grid_axes,
            "sample": {
                k: {"distribution": d.kind, **d.params} for k, d in self.sample_vars.items()
            },
            "varied_keys": self.varied_keys,
        }

    def fingerprint(self) -> str:
        """Hash of the definition and the base scenario's data (resume consistency check)."""
        d = self.definition()
        d.pop("sweep_file")
        d.pop("title")
        d["base"] = self.base_data
        text = json.dumps(d, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _qmc_engine(cls: type, d: int, rng: np.random.Generator, **kw: Any) -> Any:
    try:
        return cls(d, rng=rng, **kw)
    except TypeError:  # scipy < 1.15 names it seed
        return cls(d, seed=rng, **kw)


# --- loading -------------------------------------------------------------------------------
def load_sweep(path: Path | str, *, check_keys: bool = True) -> Sweep:
    """Read and validate a sweep file (and its base scenario)."""
    p = Path(path)
    if not p.is_file():
        raise SweepError(f"{p}: sweep file not found")
    return parse_sweep(read_toml(p, "sweep file", SweepError), p.resolve(), check_keys=check_keys)


def parse_sweep(
    data: Mapping[str, Any], path: Path | str | None = None, *, check_keys: bool = True
) -> Sweep:
    """Validate sweep ``data``. ``check_keys``: also check that the base scenario accepts
    every varied key (with a representative value), so a misspelt key is one error here and
    not one error per case."""
    path = Path(path).resolve() if path is not None else None
    ctx = _Context(path)
    limit = max_sweep_cases()
    for key in data:
        if key not in TOP_KEYS:
            raise ctx.error(key, data[key], "the keys " + ", ".join(TOP_KEYS))
    base = data.get("base", _MISSING)
    if not isinstance(base, str) or not base:
        raise ctx.error("base", base, "the path of the base scenario file (relative to the sweep)")
    base_path = Path(base)
    if not base_path.is_absolute():
        base_path = (path.parent if path else Path.cwd()) / base_path
    base_path = base_path.resolve()
    if not base_path.is_file():
        raise ctx.error("base", base, f"an existing scenario file ({base_path} does not exist)")
    base_data = read_toml(base_path, "base scenario", SweepError)
    title = data.get("title", path.stem if path else "sweep")
    if not isinstance(title, str):
        raise ctx.error("title", title, "a string")

    tables: dict[str, dict[str, Any]] = {}
    for section in ("set", "list", "grid", "sample"):
        table = data.get(section, {})
        if not isinstance(table, dict):
            raise ctx.error(section, table, 'a table of dotted scenario keys ("ship.x" = ...)')
        tables[section] = table
    seen: dict[str, str] = {}
    for section, table in tables.items():
        for key in table:
            if key in seen:
                raise ctx.error(
                    f"{section}.{_q(key)}",
                    table[key],
                    f"one section per key ({key!r} is already in [{seen[key]}])",
                )
            seen[key] = section
            if not key or any(not part for part in key.split(".")):
                raise ctx.error(f"{section}.{_q(key)}", key, 'a dotted scenario key ("ship.x")')

    set_values = {}
    for key, value in tables["set"].items():
        if isinstance(value, dict):
            raise ctx.error(f"set.{_q(key)}", value, "a value (number, string, boolean, list)")
        set_values[key] = value

    list_values: dict[str, list[Any]] = {}
    length = None
    for key, values in tables["list"].items():
        if not isinstance(values, list) or not values:
            raise ctx.error(f"list.{_q(key)}", values, "a non-empty list of values")
        if length is not None and len(values) != length:
            raise ctx.error(
                f"list.{_q(key)}",
                values,
                f"a list of {length} values (the [list] keys are "
                "zipped: every list has the same length)",
            )
        length = len(values)
        list_values[key] = list(values)

    grid_axes: dict[str, list[Any]] = {}
    for key, values in tables["grid"].items():
        where = f"grid.{_q(key)}"
        if isinstance(values, dict):
            allowed = "{start, stop, num} with num an integer >= 1"
            if set(values) != {"start", "stop", "num"}:
                raise ctx.error(where, values, allowed)
            start, stop, num = values["start"], values["stop"], values["num"]
            if not (_is_number(start) and _is_number(stop)):
                raise ctx.error(where, values, allowed + " and finite start, stop")
            if not isinstance(num, int) or isinstance(num, bool) or num < 1:
                raise ctx.error(f"{where}.num", num, "an integer >= 1")
            if num > limit:  # before numpy allocates the axis
                raise ctx.error(
                    f"{where}.num", num, f"at most {limit} ({MAX_CASES_ENV}: cases per sweep)"
                )
            values = [float(x) for x in np.linspace(start, stop, num)]
        if not isinstance(values, list) or not values:
            raise ctx.error(where, values, "a non-empty list of values or {start, stop, num}")
        grid_axes[key] = list(values)

    sample_vars = {key: _parse_distribution(ctx, key, t) for key, t in tables["sample"].items()}

    design = data.get("design", "random")
    if design not in SAMPLING_PLANS:
        raise ctx.error("design", design, ", ".join(SAMPLING_PLANS))
    seed = data.get("seed")
    n_sample = 0
    if sample_vars:
        if seed is _MISSING or seed is None:
            raise ctx.error("seed", _MISSING, "an integer >= 0 (random sampling is seeded)")
        n_sample = data.get("cases", _MISSING)
        if not isinstance(n_sample, int) or isinstance(n_sample, bool) or n_sample < 1:
            raise ctx.error("cases", n_sample, "an integer >= 1 (the number of sampled cases)")
    elif "cases" in data:
        raise ctx.error("cases", data["cases"], "only with a [sample] section")
    if seed is not None and (not isinstance(seed, int) or isinstance(seed, bool) or seed < 0):
        raise ctx.error("seed", seed, "an integer >= 0")

    sweep = Sweep(
        path=path,
        base_path=base_path,
        base_data=base_data,
        title=title,
        seed=seed,
        design=design,
        n_sample=n_sample,
        set_values=set_values,
        list_values=list_values,
        grid_axes=grid_axes,
        sample_vars=sample_vars,
    )
    n = sweep.n_cases  # a product of integers: exact however large, nothing generated yet
    if n > limit:
        n_s = sweep.n_sample if sample_vars else 1
        raise SweepError(
            f"{ctx.where}: cases = {n} (list {sweep.n_list} x grid {sweep.n_grid} x sample {n_s}) "
            f"is invalid; allowed: at most {limit} cases ({MAX_CASES_ENV}); this design "
            f"would take about {_size(design_bytes(n, len(sweep.varied_keys)))} of memory "
            "before its first case runs"
        )
    if check_keys:
        _check_keys(ctx, sweep, tables)
    return sweep


def _check_keys(ctx: _Context, sweep: Sweep, tables: Mapping[str, Mapping[str, Any]]) -> None:
    """The base scenario (with [set]) must be valid, and accept every varied key with at least
    one of its values (a misspelt key, or one outside the scenario format, fails here)."""
    import copy

    base = copy.deepcopy(sweep.base_data)
    for key, value in sweep.set_values.items():
        set_key_path(base, key, value)
    try:
        base_scenario = parse_scenario(base, sweep.base_path)
    except ScenarioError as error:
        raise SweepError(
            f"{ctx.where}: the base scenario with the [set] values is invalid: {error}"
        ) from None
    _check_choices(ctx, sweep, base_scenario)
    candidates: dict[str, tuple[str, Sequence[Any]]] = {}
    for key, values in sweep.list_values.items():
        candidates[key] = ("list", values)
    for key, values in sweep.grid_axes.items():
        candidates[key] = ("grid", values)
    for key, dist in sweep.sample_vars.items():
        candidates[key] = ("sample", [dist.representative()])
    for key, (section, values) in candidates.items():
        error: ScenarioError | None = None
        for value in values[:20]:
            data = copy.deepcopy(base)
            try:
                set_key_path(data, key, value)
                parse_scenario(data, sweep.base_path)
                error = None
                break
            except ScenarioError as e:
                error = e
            except (TypeError, KeyError, IndexError, ValueError, AttributeError) as e:
                raise ctx.error(
                    f"{section}.{_q(key)}", key, f"a key path of the scenario format ({e})"
                ) from None
        if error is not None:
            raise SweepError(
                f"{ctx.where}: [{section}] key {key!r}: the base scenario rejects it with "
                f"every value tried ({values[0]!r}, ...): {error}"
            )


def key_choices(scenario: Scenario, key: str) -> tuple[str, ...]:
    """The values a categorical scenario key accepts (``seabed.rock_shape`` -> ``("cone",
    ...)``), or ``()`` for a key that is not a choice (numbers, free text, unknown keys)."""
    section, _, name = key.rpartition(".")
    if section.startswith("seabed.rock[") and section.endswith("]"):
        # a [[seabed.rock]] table's key is the Seabed's rock parameter without "rock_"
        seabed = scenario.role("seabed")
        var = seabed.variables.get(f"rock_{name}") if seabed is not None else None
        return tuple(var.choices) if var is not None else ()
    for spec in scenario.fmus:
        if spec.section == section:
            var = spec.variables.get(name)
            return tuple(var.choices) if var is not None else ()
    return ()


def _categorical_values(sweep: Sweep) -> dict[str, tuple[str, list[Any]]]:
    """key -> (where in the sweep file, the values it lists) of every list, grid and discrete
    key: the keys whose values are written out and can be checked one by one."""
    out: dict[str, tuple[str, list[Any]]] = {}
    for key, values in sweep.list_values.items():
        out[key] = (f"list.{_q(key)}", values)
    for key, values in sweep.grid_axes.items():
        out[key] = (f"grid.{_q(key)}", values)
    for key, dist in sweep.sample_vars.items():
        if dist.kind == "discrete":
            out[key] = (f"sample.{_q(key)}.values", dist.params["values"])
    return out


def _check_choices(ctx: _Context, sweep: Sweep, scenario: Scenario) -> None:
    """Every value of a categorical key (one with a fixed set of choices, like
    ``seabed.rock_shape``) must be one of its choices: a misspelt shape in a grid is one error
    naming the file, the key, the value and the choices, not a quarter of the cases invalid.
    A continuous distribution over such a key is refused likewise."""
    for key, dist in sweep.sample_vars.items():
        choices = key_choices(scenario, key)
        if choices and dist.kind != "discrete":
            raise ctx.error(
                f"sample.{_q(key)}.distribution",
                dist.kind,
                f'"discrete" (the key is categorical: one of {", ".join(map(repr, choices))})',
            )
    for key, (where, values) in _categorical_values(sweep).items():
        choices = key_choices(scenario, key)
        if not choices:
            continue
        for value in values:
            if not isinstance(value, str) or value not in choices:
                raise ctx.error(where, value, "one of " + ", ".join(map(repr, choices)))


__all__ = [
    "SAMPLING_PLANS",
    "DISTRIBUTIONS",
    "DEFAULT_MAX_SWEEP_CASES",
    "MAX_CASES_ENV",
    "Case",
    "Distribution",
    "Sweep",
    "SweepError",
    "design_bytes",
    "key_choices",
    "load_sweep",
    "max_sweep_cases",
    "parse_sweep",
]
