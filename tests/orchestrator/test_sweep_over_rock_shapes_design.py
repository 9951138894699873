"""Sweeps that vary the rock's shape, a categorical key: a grid of shapes x sizes expands to
the full factorial in case-index order, [list] strings are zipped, discrete sampling draws
strings with their weights, and a value that is not a rock shape is one located SweepError
(file, key, value, the shapes allowed) before any case exists."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest
from groundsim.fmus.common.rock_geometry import ROCK_SHAPES
from groundsim.orchestrator.sweeps.design import SweepError, load_sweep
from support.sweep_helpers import write_sweep

SHAPES = ["cone", "paraboloid", "truncated_cone", "ridge"]
EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "sweep_rock_shapes.toml"


def test_grid_of_shapes_and_tip_radii_is_the_full_factorial_in_index_order(tmp_path) -> None:
    body = (
        "[grid]\n"
        '"seabed.rock_shape" = ["cone", "paraboloid", "truncated_cone", "ridge"]\n'
        '"seabed.rock_tip_radius" = [0.5, 1.0, 2.0]\n'
    )
    sweep = load_sweep(write_sweep(tmp_path, body))
    cases = sweep.cases()
    expected = list(itertools.product(SHAPES, [0.5, 1.0, 2.0]))  # row-major: shape outer
    assert sweep.n_cases == 12 and len(cases) == 12
    assert [(c.inputs["seabed.rock_shape"], c.inputs["seabed.rock_tip_radius"]) for c in cases] == (
        expected
    )
    assert sweep.varied_keys == ["seabed.rock_shape", "seabed.rock_tip_radius"]
    for case in (cases[0], cases[5], cases[11]):  # the case's scenario really has that rock
        seabed = sweep.scenario(case).seabed
        assert seabed["rock_shape"] == case.inputs["seabed.rock_shape"]
        assert seabed["rock_tip_radius"] == case.inputs["seabed.rock_tip_radius"]


def test_list_of_shapes_is_zipped_with_the_other_lists(tmp_path) -> None:
    body = (
        "[list]\n"
        '"seabed.rock_shape" = ["ridge", "cone", "ridge"]\n'
        '"seabed.rock_semi_apex_angle" = [0.5, 0.7, 0.9]\n'
    )
    cases = load_sweep(write_sweep(tmp_path, body)).cases()
    assert [tuple(c.inputs.values()) for c in cases] == [
        ("ridge", 0.5),
        ("cone", 0.7),
        ("ridge", 0.9),
    ]


def test_discrete_sampling_of_shapes_follows_the_inverse_cdf_of_the_weights(tmp_path) -> None:
    body = (
        "seed = 7\ncases = 60\n"
        '[sample."seabed.rock_shape"]\n'
        'distribution = "discrete"\n'
        'values = ["cone", "paraboloid", "ridge"]\n'
        "weights = [1.0, 0.0, 3.0]\n"
    )
    sweep = load_sweep(write_sweep(tmp_path, body))
    drawn = [c.inputs["seabed.rock_shape"] for c in sweep.cases()]
    u = sweep.design_points()[:, 0]
    # independently: cumulative weights 0.25, 0.25, 1.0; "cone" below 0.25, "ridge" above
    expected = ["cone" if x < 0.25 else "ridge" for x in u]
    assert drawn == expected
    assert "paraboloid" not in drawn and {"cone", "ridge"} <= set(drawn)


@pytest.mark.parametrize(
    "body, where, value",
    [
        (
            '[grid]\n"seabed.rock_shape" = ["cone", "sphere"]\n',
            'grid."seabed.rock_shape"',
            "'sphere'",
        ),
        ('[grid]\n"seabed.rock_shape" = ["cone", 3]\n', 'grid."seabed.rock_shape"', "3"),
        (
            '[list]\n"seabed.rock_shape" = ["ridge", "Cone"]\n',
            'list."seabed.rock_shape"',
            "'Cone'",
        ),
        (
            'seed = 1\ncases = 4\n[sample."seabed.rock_shape"]\ndistribution = "discrete"\n'
            'values = ["cone", "paraboloid", "trunc_cone"]\n',
            'sample."seabed.rock_shape".values',
            "'trunc_cone'",
        ),
    ],
)
def test_a_value_that_is_no_rock_shape_is_a_located_error(tmp_path, body, where, value) -> None:
    path = write_sweep(tmp_path, body)
    with pytest.raises(SweepError) as info:
        load_sweep(path)
    message = str(info.value)
    assert message.startswith(f"{path}: {where} = {value} is invalid; allowed: one of ")
    for shape in ROCK_SHAPES:
        assert repr(shape) in message


def test_a_continuous_distribution_over_the_shape_is_a_located_error(tmp_path) -> None:
    body = (
        'seed = 1\ncases = 4\n[sample."seabed.rock_shape"]\n'
        'distribution = "uniform"\nlow = 0.0\nhigh = 1.0\n'
    )
    path = write_sweep(tmp_path, body)
    with pytest.raises(SweepError, match="distribution = 'uniform' is invalid") as info:
        load_sweep(path)
    assert str(info.value).startswith(f'{path}: sample."seabed.rock_shape".distribution')
    assert '"discrete"' in str(info.value) and "'truncated_cone'" in str(info.value)


def test_numeric_discrete_values_of_a_numeric_key_are_not_taken_for_categories(tmp_path) -> None:
    body = (
        'seed = 3\ncases = 8\n[sample."seabed.rock_tip_radius"]\ndistribution = "discrete"\n'
        "values = [0.5, 1.0, 2.0]\n"
    )
    drawn = [
        c.inputs["seabed.rock_tip_radius"] for c in load_sweep(write_sweep(tmp_path, body)).cases()
    ]
    assert set(drawn) <= {0.5, 1.0, 2.0} and len(drawn) == 8


def test_the_rock_shapes_example_expands_to_every_shape_and_tip_radius() -> None:
    sweep = load_sweep(EXAMPLE)
    pairs = [
        (c.inputs["seabed.rock_shape"], c.inputs["seabed.rock_tip_radius"]) for c in sweep.cases()
    ]
    assert pairs == list(itertools.product(SHAPES, [0.25, 0.5, 1.0, 2.0]))
    assert sweep.scenario(sweep.cases()[-1]).seabed["rock_depth"] == 8.5


def test_a_rock_table_shape_is_checked_like_the_single_rock_key(tmp_path) -> None:
    """``seabed.rock[1].shape`` of a [[seabed.rock]] base is the Seabed's rock_shape: a value
    that is no shape is refused when the sweep loads, not case by case."""
    base = Path(__file__).resolve().parents[2] / "examples" / "rock_two_rocks_raking.toml"
    path = tmp_path / "sweep.toml"
    path.write_text(f'base = "{base}"\n[grid]\n"seabed.rock[1].shape" = ["cone", "pyramid"]\n')
    with pytest.raises(SweepError) as info:
        load_sweep(path)
    assert str(info.value).startswith(
        f"{path}: grid.\"seabed.rock[1].shape\" = 'pyramid' is invalid; allowed: one of "
    )
    path.write_text(f'base = "{base}"\n[grid]\n"seabed.rock[1].shape" = ["cone", "ridge"]\n')
    assert len(load_sweep(path).cases()) == 2
