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

#: relative tolerance added to ``xtol`` (4 eps, brentq's default ``rtol``)
RTOL = 4.0 * 2.220446049250313e-16


def brent_root(
    f: Callable[[float], float],
    a: float,
    b: float,
    *,
    xtol: float = 2e-12,
    rtol: float = RTOL,
    max_iterations: int = 100,
) -> float:
    """x in [a, b] with f(x) = 0 to within ``xtol + rtol |x|``; f(a) and f(b) must differ in
    sign. The iteration is scipy's ``brentq`` variant of Brent's method step for step (the
    same interpolation formulas in the same order), so both give the same root to the bit.

    Raises ``ValueError`` if f(a) and f(b) do not bracket a root, if f is not finite at a
    trial point, or if the bracket does not shrink to the tolerance in ``max_iterations``."""
    x_prev, x_cur = float(a), float(b)
    f_prev, f_cur = f(x_prev), f(x_cur)
    if not (math.isfinite(f_prev) and math.isfinite(f_cur)):
        raise ValueError(f"brent_root: f({a!r}) = {f_prev!r}, f({b!r}) = {f_cur!r}: not finite")
    if f_prev == 0.0:
        return x_prev
    if f_cur == 0.0:
        return x_cur
    if (f_prev > 0.0) == (f_cur > 0.0):
        raise ValueError(
            f"brent_root: f({a!r}) = {f_prev!r} and f({b!r}) = {f_cur!r} do not bracket a root"
        )
    x_blk = f_blk = s_prev = s_cur = 0.0
    for _ in range(max_iterations):
        if f_prev != 0.0 and f_cur != 0.0 and (f_prev < 0.0) != (f_cur < 0.0):
            # the root lies between x_prev and x_cur: x_prev becomes the far end of the bracket
            x_blk, f_blk = x_prev, f_prev
            s_prev = s_cur = x_cur - x_prev
        if abs(f_blk) < abs(f_cur):  # keep the better estimate in x_cur
            x_prev, x_cur, x_blk = x_cur, x_blk, x_cur
            f_prev, f_cur, f_blk = f_cur, f_blk, f_cur
        delta = (xtol + rtol * abs(x_cur)) / 2.0
        s_bis = (x_blk - x_cur) / 2.0
        if f_cur == 0.0 or abs(s_bis) < delta:
            return x_cur
        if abs(s_prev) > delta and abs(f_cur) < abs(f_prev):
            if x_prev == x_blk:  # secant through the two ends
                s_try = -f_cur * (x_cur - x_prev) / (f_cur - f_prev)
            else:  # inverse quadratic interpolation through three points
                d_prev = (f_prev - f_cur) / (x_prev - x_cur)
                d_blk = (f_blk - f_cur) / (x_blk - x_cur)
                s_try = (
                    -f_cur * (f_blk * d_blk - f_prev * d_prev) / (d_blk * d_prev * (f_blk - f_prev))
                )
            if 2.0 * abs(s_try) < min(abs(s_prev), 3.0 * abs(s_bis) - delta):
                s_prev, s_cur = s_cur, s_try  # the interpolation step is short enough: take it
            else:
                s_prev = s_cur = s_bis
        else:
            s_prev = s_cur = s_bis
        x_prev, f_prev = x_cur, f_cur
        x_cur += s_cur if abs(s_cur) > delta else (delta if s_bis > 0.0 else -delta)
        f_cur = f(x_cur)
        if not math.isfinite(f_cur):
            raise ValueError(f"brent_root: f({x_cur!r}) = {f_cur!r} is not finite")
    raise ValueError(f"brent_root: no convergence to {xtol:g} in {max_iterations} iterations")
