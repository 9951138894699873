"""The soil reaction's chunked dot products over the buried panels against exact sums: ``a @ b``
bit for bit up to ``DOT_CHUNK`` panels, and within the rounding of a float64 dot product of
the exactly rounded sum (``math.fsum``) beyond, where they are summed in chunks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from groundsim.fmus.seabed.soft_soil import DOT_CHUNK, _panel_dot


@pytest.mark.parametrize("n", [1, 7, 4096, DOT_CHUNK])
def test_one_chunk_is_the_plain_dot_product(n):
    rng = np.random.default_rng(n)
    a, b = rng.standard_normal(n), rng.standard_normal(n)
    assert _panel_dot(a, b) == a @ b


@pytest.mark.parametrize("n", [DOT_CHUNK + 1, 2 * DOT_CHUNK, 2 * DOT_CHUNK + 3, 61_234])
def test_chunked_sum_against_exact_sum(n):
    rng = np.random.default_rng(n)
    a, b = rng.standard_normal(n), rng.standard_normal(n)
    exact = math.fsum((a * b).tolist())
    # the bound of a recursively summed dot product, n eps sum|a_i b_i| (with margin)
    bound = n * np.finfo(float).eps * float(np.abs(a * b).sum())
    assert abs(float(_panel_dot(a, b)) - exact) <= bound
