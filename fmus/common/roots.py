"""Root of a scalar function on a bracket, without importing scipy.optimize.

Why not ``scipy.optimize.brentq``: importing ``scipy.optimize`` costs 0.3 s here (it pulls in
``scipy.linalg`` and ``scipy.sparse``), paid by every FMU instantiation that generates a hull
and by every whole ``groundsim run``; the FMUs need nothing else from it. ``brent_root`` is
Brent's method (R. P. Brent, *Algorithms for Minimization without Derivatives*, 1973, ch. 4:
inverse quadratic interpolation, secant and bisection steps, always keeping a bracket), the
algorithm ``brentq`` implements; tests/common/test_roots_against_scipy_brentq.py checks it
against ``brentq`` on smooth, flat and kinked functions.
"""

from __future__ import annotations

import math
from collections.abc import Callable

#: relative tolerance added to ``xtol`` (4 eps, as brentq's default ``rtol``)
RTOL = 4.0 * 2.220446049250313e-16


def brent_root(
    f: Callable[[float], float],
    a: float,
    b: float,
    *,
    xtol: float = 2e-12,
    max_iterations: int = 200,
) -> float:
    """x in [a, b] with f(x) = 0 to within ``xtol``; f(a) and f(b) must differ in sign.

    Raises ``ValueError`` if they do not, or if the bracket does not shrink to the tolerance
    in ``max_iterations`` evaluations (a non-finite f)."""
    fa, fb = f(a), f(b)
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if not (math.isfinite(fa) and math.isfinite(fb)) or (fa > 0.0) == (fb > 0.0):
        raise ValueError(
            f"brent_root: f({a!r}) = {fa!r} and f({b!r}) = {fb!r} do not bracket a root"
        )
    c, fc = a, fa
    d = e = b - a
    for _ in range(max_iterations):
        if (fb > 0.0) == (fc > 0.0):  # keep the root between b and c
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):  # b is the best estimate
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 2.0 * RTOL * abs(b) + 0.5 * xtol
        m = 0.5 * (c - b)
        if abs(m) <= tol or fb == 0.0:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:  # secant
                p, q = 2.0 * m * s, 1.0 - s
            else:  # inverse quadratic interpolation
                q, r = fa / fc, fb / fc
                p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0.0:
                q = -q
            else:
                p = -p
            if 2.0 * p < min(3.0 * m * q - abs(tol * q), abs(e * q)):
                e, d = d, p / q  # the interpolation is accepted
            else:
                d = e = m  # bisection
        else:
            d = e = m
        a, fa = b, fb
        b += d if abs(d) > tol else math.copysign(tol, m)
        fb = f(b)
        if not math.isfinite(fb):
            raise ValueError(f"brent_root: f({b!r}) = {fb!r} is not finite")
    raise ValueError(f"brent_root: no convergence to {xtol:g} in {max_iterations} evaluations")
