"""``fmus.common.roots.brent_root`` against scipy's ``brentq``, whose variant of Brent's method
it follows step for step: the same root to the bit and the same number of evaluations on
smooth, flat, kinked and steep functions at two tolerances, and a clear error when there is no
bracket or the function is not finite."""

from __future__ import annotations

import math

import pytest
from groundsim.fmus.common.roots import brent_root
from scipy.optimize import brentq

CASES = [
    ("cubic", lambda x: x**3 - 2.0 * x - 5.0, 2.0, 3.0),
    ("cosine", lambda x: math.cos(x) - x, 0.0, 1.0),
    ("flat near the root", lambda x: (x - 1.0) ** 5, 0.0, 3.0),
    ("kink", lambda x: abs(x - 0.3) - 0.1, 0.3, 2.0),
    ("steep", lambda x: math.exp(20.0 * x) - 1e4, 0.0, 2.0),
    ("step-like", lambda x: math.tanh(1e4 * (x - 0.123456)), 0.0, 1.0),
]


@pytest.mark.parametrize("xtol", [1e-6, 1e-10])
@pytest.mark.parametrize(("name", "f", "a", "b"), CASES, ids=[c[0] for c in CASES])
def test_the_root_and_its_cost_are_brentqs(name, f, a, b, xtol) -> None:
    calls = {"ours": 0, "scipy": 0}

    def counted(key):
        def g(x: float) -> float:
            calls[key] += 1
            return f(x)

        return g

    ours = brent_root(counted("ours"), a, b, xtol=xtol)
    ref = brentq(counted("scipy"), a, b, xtol=xtol)
    assert ours == ref, (ours, ref)  # bit for bit: hulls solved with either are identical
    assert calls["ours"] == calls["scipy"], calls


def test_a_bracket_without_a_sign_change_is_an_error() -> None:
    with pytest.raises(ValueError, match="do not bracket a root"):
        brent_root(lambda x: x * x + 1.0, -1.0, 1.0)


def test_a_non_finite_value_inside_the_bracket_is_an_error() -> None:
    with pytest.raises(ValueError, match="not finite"):
        brent_root(lambda x: math.nan if 0.2 < x < 0.8 else x - 0.5, 0.0, 1.0)
