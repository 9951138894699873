"""Resource limits set in the environment (docs/reliability.md section 2): one reader, so every
limit is parsed, defaulted and refused the same way."""

from __future__ import annotations

import math
import os


def environment_limit(
    name: str,
    default: float,
    error: type[Exception],
    *,
    whole: bool = False,
    allowed: str = "a positive number",
) -> float:
    """The limit in environment variable ``name``, or ``default`` when it is unset or blank.

    A value that is not a finite positive number (with ``whole``: a whole number >= 1) raises
    ``error`` naming the variable, its text and ``allowed``: a limit that cannot be read must
    not silently become another one."""
    text = os.environ.get(name)
    if text is None or not text.strip():
        return default
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    ok = math.isfinite(value) and (value >= 1 and value == int(value) if whole else value > 0)
    if not ok:
        raise error(f"environment {name} = {text!r} is invalid; allowed: {allowed}")
    return value
