"""The [sweep] table: ranges, grids, random draws, validation of every point at once."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fem_tether.errors import CaseError
from fem_tether.resources import bundled_sweep_paths
from fem_tether.sweep.expand import load_sweep, parse_sweep

BASE = {
    "case": {"name": "taut"},
    "tether": {"length": 100.0, "mass_per_length": 0.5, "axial_stiffness": 1.0e6},
    "tension": {"model": "uniform", "value": 100.0},
    "solver": {"modes": 3},
}


def _plan(sweep: dict, base: dict = BASE):
    return parse_sweep({**base, "sweep": sweep}, "s.toml")


def _values(plan, key):
    return [p.values[key] for p in plan.points]


def test_linspace_and_logspace_end_points_and_counts():
    plan = _plan({"tension.value": {"linspace": [100.0, 200.0, 5]}})
    assert _values(plan, "tension.value") == [100.0, 125.0, 150.0, 175.0, 200.0]
    plan = _plan({"tension.value": {"logspace": [10.0, 1000.0, 3]}})
    # end points are values (numpy.geomspace), not exponents
    assert_allclose(_values(plan, "tension.value"), [10.0, 100.0, 1000.0], rtol=1e-15)


def test_integer_linspace_stays_integer_for_counts():
    plan = _plan({"solver.modes": {"linspace": [1, 5, 3]}})
    assert _values(plan, "solver.modes") == [1, 3, 5]
    assert all(type(v) is int for v in _values(plan, "solver.modes"))


def test_product_grid_first_parameter_slowest_and_zip_side_by_side():
    plan = _plan({"tension.value": [100.0, 200.0], "tether.length": [50.0, 60.0, 70.0]})
    assert len(plan.points) == 6 and plan.shape == (2, 3)
    assert [(p.values["tension.value"], p.values["tether.length"]) for p in plan.points] == [
        (100.0, 50.0),
        (100.0, 60.0),
        (100.0, 70.0),
        (200.0, 50.0),
        (200.0, 60.0),
        (200.0, 70.0),
    ]
    # serpentine chain: consecutive points differ in one grid index by one
    assert list(plan.chain) == [0, 1, 2, 5, 4, 3]
    plan = _plan({"tension.value": [100.0, 200.0], "tether.length": [50.0, 60.0], "grid": "zip"})
    assert [(p.values["tension.value"], p.values["tether.length"]) for p in plan.points] == [
        (100.0, 50.0),
        (200.0, 60.0),
    ]


def test_nested_table_form_is_the_dotted_key():
    a = _plan({"tension.value": [100.0, 200.0]})
    b = _plan({"tension": {"value": [100.0, 200.0]}})
    assert [p.key for p in a.points] == [p.key for p in b.points]
    assert b.points[1].tables["tension"] == {"model": "uniform", "value": 200.0}


def test_random_draws_reproducible_per_seed_and_independent_of_other_parameters():
    spec = {"tension.value": {"normal": [100.0, 5.0]}, "samples": 400, "seed": 7}
    first = _values(_plan(spec), "tension.value")
    assert first == _values(_plan(spec), "tension.value")
    assert first != _values(_plan({**spec, "seed": 8}), "tension.value")
    # adding a parameter leaves the draws of the others unchanged
    both = _plan({**spec, "tether.length": {"uniform": [90.0, 110.0]}})
    assert _values(both, "tension.value") == first
    length = np.array(_values(both, "tether.length"))
    assert length.min() >= 90.0 and length.max() <= 110.0
    # the sample statistics within 5 standard errors of the distribution's
    x = np.array(first)
    assert abs(x.mean() - 100.0) < 5 * 5.0 / np.sqrt(x.size)
    assert abs(x.std() - 5.0) < 5 * 5.0 / np.sqrt(2 * x.size)


def test_random_times_listed_in_a_product():
    plan = _plan(
        {"tether.length": [50.0, 60.0], "tension.value": {"uniform": [90.0, 110.0]}, "samples": 3}
    )
    assert plan.shape == (2, 3) and len(plan.points) == 6
    # the same 3 draws at each length
    assert _values(plan, "tension.value")[:3] == _values(plan, "tension.value")[3:]


def test_every_sweep_table_problem_reported_at_once():
    with pytest.raises(CaseError) as info:
        _plan(
            {
                "tension.value": {"linspace": [1.0, 2.0]},
                "tether.length": [],
                "grid": "diagonal",
                "outputs": ["frequency"],
                "seed": 3,
                "tether.mass_per_length": {"logspace": [0.0, 1.0, 3]},
                "case.name": ["a", "b"],
                "bogus": [1],
            }
        )
    text = "\n".join(info.value.problems)
    for needle in (
        "sweep.tension.value",
        "sweep.tether.length",
        "sweep.grid = 'diagonal'",
        "unknown output 'frequency'",
        "sweep.seed = 3: applies only to random",
        "values, like numpy.geomspace",
        "case.name cannot be swept",
        "sweep.bogus",
    ):
        assert needle in text, needle
    assert len(info.value.problems) == 8


def test_point_problems_grouped_and_all_reported_before_running():
    with pytest.raises(CaseError) as info:
        _plan(
            {
                "tension.value": [100.0, -1.0, 0.0],
                "tether.length": [10.0, -2.0],
                "tether.colour": ["red"],
            }
        )
    problems = info.value.problems
    # the unknown key is in every point: once; each bad value names its points
    assert sum(": tether.colour = 'red': unknown key" in m for m in problems) == 1
    assert any(m.startswith("s.toml: every sweep point: tether.colour") for m in problems)
    assert len(problems) == 4
    assert any(
        "tension.value = -1.0: expected > 0" in m and "sweep points 2" in m for m in problems
    )
    assert any("tether.length = -2.0" in m for m in problems)


def test_zip_of_unequal_lengths_and_samples_missing():
    with pytest.raises(CaseError, match="one length"):
        _plan({"tension.value": [1.0, 2.0], "tether.length": [1.0], "grid": "zip"})
    with pytest.raises(CaseError, match="sweep.samples: missing"):
        _plan({"tension.value": {"normal": [100.0, 1.0]}})


@pytest.mark.parametrize("path", bundled_sweep_paths(), ids=lambda p: p.stem)
def test_bundled_sweeps_are_valid(path):
    plan = load_sweep(path)
    assert plan.name == path.stem and len(plan.points) >= 2


def test_the_bundled_sweeps_are_there_and_reached_by_name():
    import fem_tether as ft

    assert {p.stem for p in bundled_sweep_paths()} >= {"sweep-spin-rate", "sweep-mass-ratio"}
    assert ft.load_sweep("sweep-spin-rate").parameters == ("tension.spin_rate",)
