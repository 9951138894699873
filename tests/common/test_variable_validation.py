"""Parameter range checks name the parameter, the value and the allowed range."""

import math

import pytest
from groundsim.fmus.common.variables import ParameterError, check_parameters, parameter

SPECS = (
    parameter("mass", 1.0e6, "kg", "displacement mass", minimum=0.0, min_exclusive=True),
    parameter("zeta", 0.1, "1", "damping ratio", minimum=0.0, maximum=1.0, max_exclusive=True),
    parameter("added_mass_ratio", math.nan, "1", "NaN = empirical", minimum=0.0, auto=True),
    parameter("shape", "v_bow", "", "bow shape", choices=("v_bow", "bulb")),
)


def test_defaults_complete_and_pass():
    values = check_parameters(SPECS, {})
    assert values["mass"] == 1.0e6 and math.isnan(values["added_mass_ratio"])


@pytest.mark.parametrize(
    ("name", "value", "fragment"),
    [
        ("mass", -5.0, "'mass' = -5.0 kg is invalid: allowed (0, inf) kg"),
        ("mass", 0.0, "(0, inf) kg"),
        ("zeta", 1.0, "[0, 1)"),
        ("zeta", math.inf, "'zeta' = inf is invalid: must be finite; allowed [0, 1)"),
        ("mass", math.inf, "'mass' = inf kg is invalid: must be finite; allowed > 0 kg"),
        ("mass", math.nan, "'mass' = nan kg is invalid: not a number; allowed > 0 kg"),
        ("added_mass_ratio", -1.0, "or NaN"),
        ("shape", "round", "one of 'v_bow', 'bulb'"),
    ],
)
def test_bad_values_are_located(name, value, fragment):
    with pytest.raises(ParameterError) as info:
        check_parameters(SPECS, {name: value})
    assert fragment in str(info.value)
    assert info.value.name == name


def test_unknown_parameter_lists_allowed_names():
    with pytest.raises(KeyError, match="unknown parameter.*masss.*allowed: .*mass"):
        check_parameters(SPECS, {"masss": 1.0})


@pytest.mark.parametrize(
    ("spec", "phrase"),
    [
        (SPECS[0], "> 0 kg"),  # an open upper bound in words, not "(0, inf)"
        (SPECS[1], "[0, 1)"),
        (SPECS[2], ">= 0 or NaN (derived from the main particulars)"),
        (SPECS[3], "one of 'v_bow', 'bulb'"),
        (parameter("x", 0.0, "m", "a position"), "any finite number (in m)"),
        (parameter("d", 0.0, "m", "a draught", maximum=40.0), "<= 40 m"),
        (parameter("n", 3, "1", "a count", minimum=1), ">= 1"),
    ],
)
def test_allowed_phrase_reads_as_words(spec, phrase):
    assert spec.allowed_phrase() == phrase


def test_the_fmu_documentation_keeps_the_interval_form():
    assert SPECS[0].allowed_text() == "(0, inf) kg"  # ( or ) marks an end that is not allowed
