"""The ``modal`` analysis plug-in on the bundled cases: contract fragment and checks."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fem_tether.analyses import modal
from fem_tether.cases import load_case
from fem_tether.errors import SolveError
from fem_tether.model import Case, Fluid, RotatingTension, Tether, UniformTension
from fem_tether.plots.modal import write_figures
from fem_tether.resources import bundled_case_paths

MODAL_CASES = [p for p in bundled_case_paths() if "modal" in load_case(p).analyses]


@pytest.mark.parametrize("path", MODAL_CASES, ids=lambda p: p.stem)
def test_bundled_case_verification_checks_pass(path):
    case = load_case(path)
    out = modal.run(case, {})
    assert out.name == "modal"
    verification = [c for c in out.checks if c.kind == "verification"]
    frequency = [c for c in verification if ".fem.omega_" in c.name]
    assert len(frequency) >= case.solver.modes  # at least one plane verified per mode
    failed = [(c.name, c.rel_error) for c in verification if not c.passed]
    assert not failed
    assert len({c.name for c in out.checks}) == len(out.checks)
    fragment = out.results["modal"]
    for plane in ("in_plane", "out_of_plane"):
        fem = fragment[plane]["fem"]
        omega = np.array(fem["omega"])
        assert omega.size == case.solver.modes
        assert np.all(np.diff(omega) > 0.0)
        assert fem["dofs"] == out.data.dofs
        modes = np.array(fem["shapes"]["modes"])
        assert modes.shape == (case.solver.modes, len(fem["shapes"]["s"]))
        assert_allclose(np.max(np.abs(modes), axis=1), 1.0, rtol=1e-12)
    # a rotating frame has a Coriolis problem (free orbiting bodies: the state-space solve
    # of fem.gyroscopic)
    has_rotation = case.tension.model in ("rotating", "gravity_gradient")
    assert ("fem_coriolis" in fragment["in_plane"]) == has_rotation
    assert out.timing > 0.0


def test_tolerance_override_is_used():
    """An override replaces the default: a check that passes fails under a tolerance below
    its error, a loosened one is applied, and both record the default they replaced."""
    from fem_tether.checks import Overrides

    case = load_case([p for p in MODAL_CASES if p.stem == "taut-string"][0])
    name = "modal.in_plane.fem.omega_1.vs_exact"
    default = {c.name: c for c in modal.run(case, {}).checks}[name]
    assert default.passed and default.default_tolerance is None
    assert default.rel_error > 0.0  # discretisation and round-off: never bit-exact
    strict = dataclasses.replace(case, tolerances=Overrides({name: 0.5 * default.rel_error}))
    check = {c.name: c for c in modal.run(strict, {}).checks}[name]
    assert check.tolerance == 0.5 * default.rel_error
    assert check.default_tolerance == default.tolerance and not check.passed
    loose = dataclasses.replace(case, tolerances=Overrides({name: 5.0 * default.tolerance}))
    check = {c.name: c for c in modal.run(loose, {}).checks}[name]
    assert check.passed and check.tolerance == 5.0 * default.tolerance
    assert check.default_tolerance == default.tolerance


def test_fluid_case_checks_against_stretched_exact():
    case = Case(
        name="hose",
        tether=Tether(100.0, 0.5, 2.0e5),
        tension=UniformTension(80.0),
        fluid=Fluid(0.3, 2.0),
    )
    out = modal.run(case, {})
    names = [c.name for c in out.checks]
    assert "modal.in_plane.fem.omega_1.vs_exact" in names
    assert all(c.passed for c in out.checks if c.kind == "verification")
    assert "fem_coriolis" not in out.results["modal"]["in_plane"]


def test_divergent_fluid_case_raises_solve_error():
    case = Case(
        name="hose",
        tether=Tether(100.0, 0.5, 2.0e5),
        tension=UniformTension(80.0),
        fluid=Fluid(0.3, 20.0),
    )
    with pytest.raises(SolveError, match="divergence"):
        modal.run(case, {})


def test_figures_written(tmp_path):
    case = load_case([p for p in MODAL_CASES if p.stem == "rotating-mass-ratio-1p0"][0])
    paths = write_figures(case, modal.run(case, {}), tmp_path)
    assert [p.name for p in paths] == [
        "tension.png",
        "modes_in_plane.png",
        "modes_out_of_plane.png",
    ]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bending_cases_verified_where_a_closed_form_exists():
    beam = Case(
        name="beam",
        tether=Tether(100.0, 0.5, 1e6, bending_stiffness=50.0),
        tension=UniformTension(100.0),
    )
    out = modal.run(beam, {})
    names = [c.name for c in out.checks]
    assert "modal.out_of_plane.fem.omega_6.vs_exact" in names
    assert all(c.passed for c in out.checks)
    rotating = Case(
        name="stiff",
        tether=Tether(100.0, 0.5, 1e6, bending_stiffness=50.0),
        tension=RotatingTension(0.2, 50.0),
    )
    out = modal.run(rotating, {})
    # no closed form: the continuum solver with bending is the reference, every number
    names = {c.name for c in out.checks}
    for plane in ("in_plane", "out_of_plane"):
        for n in range(1, 7):
            assert f"modal.{plane}.fem.omega_{n}.vs_continuum" in names
            assert f"modal.{plane}.fem.shape_{n}.vs_continuum" in names
    assert {f"modal.in_plane.fem_coriolis.omega_{n}.vs_continuum" for n in range(1, 7)} <= names
    assert all(c.passed for c in out.checks)
    assert len(out.results["modal"]["in_plane"]["fem_coriolis"]["omega"]) == 6


@pytest.mark.parametrize("path", MODAL_CASES, ids=lambda p: p.stem)
def test_every_reported_number_is_verified_or_says_why_not(path):
    """omega, shapes and fem_coriolis of every bundled case: a check or a NotVerified."""
    case = load_case(path)
    out = modal.run(case, {})
    covered = {c.name.rsplit(".", 1)[0] for c in out.checks}
    covered |= {
        n.name.rsplit(".", 1)[0] if n.name.count(".") > 3 else n.name for n in out.not_verified
    }
    fragment = out.results["modal"]
    for plane, methods in fragment.items():
        for method, data in methods.items():
            for n in range(1, len(data["omega"]) + 1):
                assert f"modal.{plane}.{method}.omega_{n}" in covered, (plane, method, n)
                if method == "fem":
                    assert f"modal.{plane}.fem.shape_{n}" in covered, (plane, n)


@pytest.mark.parametrize(
    "name", ["rotating-mass-ratio-1p0", "gravity-gradient-l10-m0p8", "rotating-mass-ratio-5p0"]
)
def test_a_doubled_coriolis_matrix_fails_the_coriolis_checks(monkeypatch, name):
    """The mutant of issue 15 (passed every bundled case before): fem_coriolis is verified
    against the continuum's Coriolis problem, so doubling the matrix is a FAIL."""
    import fem_tether.fem.solve as solve
    from fem_tether.fem.coriolis import coriolis_frequencies, schur_coriolis_frequencies

    case = load_case([p for p in MODAL_CASES if p.stem == name][0])
    honest = {c.name: c for c in modal.run(case, {}).checks if "fem_coriolis" in c.name}
    assert honest and all(c.passed for c in honest.values())

    def doubled(rate, *args, **kwargs):
        return coriolis_frequencies(2.0 * rate, *args, **kwargs)

    def doubled_schur(rate, *args, **kwargs):  # the axial-eliminated solve (issue 14)
        return schur_coriolis_frequencies(2.0 * rate, *args, **kwargs)

    monkeypatch.setattr(solve, "coriolis_frequencies", doubled)
    monkeypatch.setattr(solve, "schur_coriolis_frequencies", doubled_schur)
    mutant = [c for c in modal.run(case, {}).checks if "fem_coriolis" in c.name]
    assert [c.name for c in mutant] == list(honest)
    assert any(not c.passed for c in mutant)


def test_a_wrong_mode_shape_fails_its_check(monkeypatch):
    """Shapes are verified: a sign flip of one reported shape (the w'(0) > 0 rule) or a
    shape from the wrong mode fails the shape checks."""
    import fem_tether.fem.solve as solve

    case = load_case([p for p in MODAL_CASES if p.stem == "rotating-mass-ratio-1p0"][0])
    real = solve._normalise

    def flipped(nodal, values, slopes0):
        shapes = real(nodal, values, slopes0)
        shapes[2] = -shapes[2]
        return shapes

    monkeypatch.setattr(solve, "_normalise", flipped)
    checks = {c.name: c for c in modal.run(case, {}).checks}
    for plane in ("in_plane", "out_of_plane"):
        assert not checks[f"modal.{plane}.fem.shape_3.vs_continuum"].passed
        assert checks[f"modal.{plane}.fem.shape_2.vs_continuum"].passed
